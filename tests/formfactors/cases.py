"""Configurations with known form factors, as polygons and patches."""
import math

import numpy as np

from prosim.testing import GREY, unit_cube  # noqa: F401 (re-exported for the tests)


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


def regular_polygon(radius, sides, z, up=True):
    t = 2 * np.pi * np.arange(sides) / sides
    p = np.stack([radius * np.cos(t), radius * np.sin(t), np.full(sides, z)], axis=1)
    return p if up else p[::-1]
