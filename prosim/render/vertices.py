"""Patch radiosities -> vertex radiosities, for Gouraud shading (Cohen & Greenberg 1985).

A vertex takes the area-weighted mean radiosity of the patches around it -- but only of the
patches in the same planar region (coplanar, connected, one material), so a crease or a
material edge stays sharp: the vertex is split, one copy per region that meets there. A
vertex on a region's boundary is averaged over the region's own patches beside it, so the
region's edges show its own light and do not go dark towards an unlit neighbour.
"""
from __future__ import annotations

import numpy as np

from ..records import Patches


def vertex_radiosity(patches: Patches, values: np.ndarray):
    """Split the patch vertices by region and average ``values`` onto them.

    Parameters
    ----------
    patches : Patches
    values : (n, k) float
        Per-patch quantities (radiosity: k = 3).

    Returns
    -------
    points : (m, 3) float
        Vertex positions, one per (vertex, region) pair.
    corners : (n, 4) int
        Each patch's corners as indices into ``points`` (-1 for a triangle's fourth).
    vertex_values : (m, k) float
        Area-weighted means of ``values`` over each point's patches.
    """
    values = np.asarray(values, dtype=float)
    if values.ndim != 2 or len(values) != patches.n:
        raise ValueError(f"vertex_radiosity needs one row per patch: got shape {values.shape} "
                         f"for {patches.n} patches")
    corners = patches.corners
    used = corners >= 0
    region = np.broadcast_to(patches.region[:, None], corners.shape)
    keys = np.stack([corners[used], region[used]], axis=1)
    unique, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    split = np.full(corners.shape, -1)
    split[used] = inverse
    patch_of = np.broadcast_to(np.arange(patches.n)[:, None], corners.shape)[used]
    weights = patches.areas[patch_of]
    total = np.bincount(inverse, weights=weights, minlength=len(unique))
    vertex_values = np.stack([np.bincount(inverse, weights=weights * values[patch_of, k],
                                          minlength=len(unique)) for k in range(values.shape[1])],
                             axis=1) / total[:, None]
    return patches.vertices[unique[:, 0]], split, vertex_values
