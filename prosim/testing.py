"""Procedural patch sets with known answers, for tests, benchmarks and lessons' check cells."""
from __future__ import annotations

import numpy as np

from .materials import Material
from .records import Patches

GREY = Material("grey", reflectance=(0.5, 0.5, 0.5))


def unit_cube(n: int, inner: float | None = None, material: Material = GREY) -> Patches:
    """Patches on the inside of the unit cube, n x n per face (normals inward); with
    ``inner`` = side, also the outside of a centred cube of that side, n/2 x n/2 per face.

    Faces come in the order -x, +x, -y, +y, -z, +z: faces 2k and 2k + 1 face each other.
    """
    polygons = box_faces(np.zeros(3), np.ones(3), n, inward=True)
    if inner is not None:
        lo = np.full(3, 0.5 - inner / 2)
        polygons += box_faces(lo, lo + inner, max(1, n // 2), inward=False)
    return Patches.from_polygons(polygons, material, name=f"cube {n}")


def box_faces(lo, hi, n: int, inward: bool) -> list[np.ndarray]:
    """The six faces of the box [lo, hi] cut into n x n quads, (4, 3) each, facing in or out."""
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


def check(what: str, value, expected, rtol: float = 1e-6, atol: float = 0.0) -> None:
    """A lesson's check cell: ``value`` equals ``expected`` (numbers or arrays) within
    ``rtol`` / ``atol``, or an AssertionError that says what was expected and what came."""
    value, expected = np.asarray(value, float), np.asarray(expected, float)
    if value.shape != expected.shape:
        raise AssertionError(f"{what}: expected shape {expected.shape}, got {value.shape}")
    if not np.allclose(value, expected, rtol=rtol, atol=atol):
        worst = np.abs(value - expected).max()
        shown = lambda v: np.array2string(v, precision=6, threshold=8)
        raise AssertionError(f"{what}: expected {shown(expected)} within rtol={rtol:g}, "
                             f"atol={atol:g}; got {shown(value)} (off by up to {worst:.3g})")
    print(f"✓ {what}")


def check_that(what: str, condition: bool, hint: str) -> None:
    """A lesson's check cell for a property: ``condition`` holds, or an AssertionError with
    ``hint`` (what to look at)."""
    if not condition:
        raise AssertionError(f"{what}: not yet. {hint}")
    print(f"✓ {what}")
