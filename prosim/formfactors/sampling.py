"""Points on patches and frames around their normals, shared by the sampling methods."""
from __future__ import annotations

import numpy as np

from ..records import Patches


def sample_points(patches: Patches, rows: np.ndarray, order: int):
    """Gauss quadrature points on the given patches.

    Parameters
    ----------
    order : int
        0: the centroid alone (weight 1). k >= 1: a k x k Gauss-Legendre product rule on the
        patch (bilinear map on a quad, collapsed square on a triangle), weighted by the area
        each point stands for.

    Returns
    -------
    points : (len(rows), k * k, 3) float (k = 1 for order 0)
    weights : (len(rows), k * k) float, summing to 1 per patch
    """
    if order == 0:
        return patches.centroids[rows][:, None, :], np.ones((len(rows), 1))
    x, w = np.polynomial.legendre.leggauss(int(order))
    x, w = (x + 1) / 2, w / 2
    u, v = (a.ravel() for a in np.meshgrid(x, x, indexing="ij"))
    wuv = np.outer(w, w).ravel()
    points, jac = map_square(patches, rows, np.broadcast_to(u, (len(rows), len(u))),
                             np.broadcast_to(v, (len(rows), len(v))))
    weights = wuv[None, :] * jac
    return points, weights / weights.sum(axis=1, keepdims=True)


def map_square(patches: Patches, rows, u, v):
    """Points (b, p, 3) for parameters (u, v) in the unit square on each patch, and the area
    Jacobian (b, p): bilinear on quads, the square collapsed onto the triangle otherwise."""
    poly = patches.polygons(rows)
    quad = patches.is_quad[rows]
    p0, p1, p2, p3 = (poly[:, k][:, None, :] for k in range(4))
    bilinear = ((1 - u) * (1 - v))[..., None] * p0 + (u * (1 - v))[..., None] * p1 + \
        (u * v)[..., None] * p2 + ((1 - u) * v)[..., None] * p3
    du = (1 - v)[..., None] * (p1 - p0) + v[..., None] * (p2 - p3)
    dv = (1 - u)[..., None] * (p3 - p0) + u[..., None] * (p2 - p1)
    jac_quad = np.linalg.norm(np.cross(du, dv), axis=2)
    collapsed = p0 + u[..., None] * ((1 - v)[..., None] * (p1 - p0) + v[..., None] * (p2 - p0))
    jac_tri = u * np.linalg.norm(np.cross(p1 - p0, p2 - p0), axis=2)
    points = np.where(quad[:, None, None], bilinear, collapsed)
    return points, np.where(quad[:, None], jac_quad, jac_tri)


def tangent_frames(normals: np.ndarray, angles: np.ndarray | None = None):
    """(b, 3, 3) orthonormal frames [t1, t2, n] whose third row is the normal; ``angles``
    (b,) turn the tangents about it (the hemicube's random rotation)."""
    n = normals / np.linalg.norm(normals, axis=1)[:, None]
    helper = np.where(np.abs(n[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1, axis=1)[:, None]
    t2 = np.cross(n, t1)
    if angles is not None:
        c, s = np.cos(angles)[:, None], np.sin(angles)[:, None]
        t1, t2 = c * t1 + s * t2, -s * t1 + c * t2
    return np.stack([t1, t2, n], axis=1)


def hashed_uniform(*keys) -> np.ndarray:
    """Uniform numbers in [0, 1) that are a fixed function of integer keys (arrays broadcast).

    A counter-based generator (SplitMix64 finaliser over the combined keys): a pair of
    patches gets the same samples whichever rows, batches or order it is computed in.
    """
    with np.errstate(over="ignore"):
        state = np.zeros(np.broadcast(*keys).shape, dtype=np.uint64)
        for key in keys:
            state = (state ^ np.asarray(key).astype(np.uint64)) * np.uint64(0x9E3779B97F4A7C15)
            state ^= state >> np.uint64(30)
            state *= np.uint64(0xBF58476D1CE4E5B9)
            state ^= state >> np.uint64(27)
            state *= np.uint64(0x94D049BB133111EB)
            state ^= state >> np.uint64(31)
    return (state >> np.uint64(11)).astype(np.float64) / float(1 << 53)


def stratified_points(patches: Patches, index: np.ndarray, jitter: np.ndarray) -> tuple:
    """Jittered stratified points, uniform by area, on the given patches.

    Parameters
    ----------
    index : (b,) int
        Patches to sample.
    jitter : (b, m * m, 2) float in [0, 1)
        Where in each of the m x m strata the point falls.

    Returns
    -------
    points : (b, m * m, 3) float
    weights : (b, m * m) float, summing to 1 per patch (a quad's bilinear map is not
        area-preserving: the weights carry its Jacobian)
    """
    b, mm, _ = jitter.shape
    m = int(round(np.sqrt(mm)))
    cell = np.arange(mm)
    u = (cell // m + jitter[..., 0]) / m
    v = (cell % m + jitter[..., 1]) / m
    # uniform by area: the triangle's collapse needs sqrt(u) to be area-preserving; a
    # quad's bilinear map is not, and its points carry their Jacobian as a weight
    quad = patches.is_quad[index][:, None]
    points, jac = map_square(patches, index, np.where(quad, u, np.sqrt(u)), v)
    weights = np.where(quad, jac, 1.0)
    return points, weights / weights.sum(axis=1, keepdims=True)
