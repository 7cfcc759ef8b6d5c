"""Configurations with known form factors, as polygons and patches."""
import math

import numpy as np

from prosim import Material, Patches

GREY = Material("grey", reflectance=(0.5, 0.5, 0.5))


def facing_rectangles(a, b, c):
    """An a x b rectangle at z = 0 facing up, and the same at z = c facing down."""
    lower = np.array([[0, 0, 0], [a, 0, 0], [a, b, 0], [0, b, 0]], float)
    upper = np.array([[0, 0, c], [0, b, c], [a, b, c], [a, 0, c]], float)
    return lower, upper


def hinged_rectangles(length, width_i, width_j, dihedral=90.0):
    """Rectangles sharing the edge x = z = 0, y in [0, length]: i in z = 0 (facing up), j at
    ``dihedral`` degrees from it (180 = coplanar), facing i."""
    phi = math.radians(dihedral)
    d = np.array([math.cos(phi), 0, math.sin(phi)])
    i = np.array([[0, 0, 0], [width_i, 0, 0], [width_i, length, 0], [0, length, 0]], float)
    j = np.array([[0, 0, 0], [0, length, 0], [0, length, 0] + width_j * d, width_j * d], float)
    return i, j


def unit_cube(n, inner=None):
    """Patches on the inside of the unit cube, n x n per face (normals inward); with
    ``inner`` = side, also the outside of a centred cube of that side, n/2 x n/2 per face."""
    polygons = _box_faces(np.zeros(3), np.ones(3), n, inward=True)
    if inner is not None:
        lo = np.full(3, 0.5 - inner / 2)
        polygons += _box_faces(lo, lo + inner, max(1, n // 2), inward=False)
    return Patches.from_polygons(polygons, GREY, name=f"cube {n}")


def _box_faces(lo, hi, n, inward):
    out = []
    for axis in range(3):
        others = [k for k in range(3) if k != axis]
        gu = np.linspace(lo[others[0]], hi[others[0]], n + 1)
        gv = np.linspace(lo[others[1]], hi[others[1]], n + 1)
        for side, value in ((0, lo[axis]), (1, hi[axis])):
            towards = (1 if side == 0 else -1) * (1 if inward else -1)
            for a in range(n):
                for b in range(n):
                    p = np.zeros((4, 3))
                    p[:, others[0]] = [gu[a], gu[a + 1], gu[a + 1], gu[a]]
                    p[:, others[1]] = [gv[b], gv[b], gv[b + 1], gv[b + 1]]
                    p[:, axis] = value
                    if np.sign(np.cross(p[1] - p[0], p[2] - p[0])[axis]) != towards:
                        p = p[::-1]
                    out.append(p)
    return out


def regular_polygon(radius, sides, z, up=True):
    t = 2 * np.pi * np.arange(sides) / sides
    p = np.stack([radius * np.cos(t), radius * np.sin(t), np.full(sides, z)], axis=1)
    return p if up else p[::-1]
