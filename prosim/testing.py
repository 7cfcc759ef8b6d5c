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
    ``rtol`` / ``atol``, or an AssertionError that says how far off the answer is and in
    which direction, but not the expected value (that would give the exercise away)."""
    value, expected = np.asarray(value, float), np.asarray(expected, float)
    if value.shape != expected.shape:
        raise AssertionError(f"{what}: expected an array of shape {expected.shape}, got "
                             f"{value.shape}")
    if not np.all(np.isfinite(value)):
        raise AssertionError(f"{what}: the answer holds NaN or infinity")
    wrong = ~np.isclose(value, expected, rtol=rtol, atol=atol)
    if wrong.any():
        gap = (value - expected)[wrong]
        k = int(np.argmax(np.abs(gap)))
        relative = abs(gap[k]) / max(abs(expected[wrong][k]), atol, 1e-300)
        where = "" if value.ndim == 0 else \
            f" at {wrong.sum()} of {value.size} entries (worst at index " \
            f"{tuple(int(i) for i in np.argwhere(wrong)[k])})"
        raise AssertionError(f"{what}: not yet{where}: the answer is too "
                             f"{'high' if gap[k] > 0 else 'low'}, by {_roughly(relative)} "
                             f"(allowed: rtol={rtol:g}, atol={atol:g})")
    print(f"✓ {what}")


def _roughly(relative: float) -> str:
    """A relative gap to within a power of ten: enough to tell a slip from a wrong method,
    too little to read the answer back."""
    if relative >= 10:
        return f"a factor of {10 ** np.floor(np.log10(relative)):g} or more"
    if relative >= 1:
        return "100 % or more"
    if relative <= 0:
        return "a hair"
    k = int(np.floor(np.log10(relative)))
    if k >= -2:
        return f"between {10.0 ** (k + 2):g} % and {10.0 ** (k + 3):g} %"
    return f"between 1e{k} and 1e{k + 1} relative"


def check_that(what: str, condition: bool, hint: str) -> None:
    """A lesson's check cell for a property: ``condition`` holds, or an AssertionError with
    ``hint`` (what to look at)."""
    if not condition:
        raise AssertionError(f"{what}: not yet. {hint}")
    print(f"✓ {what}")
