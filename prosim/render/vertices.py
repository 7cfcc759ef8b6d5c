"""Patch radiosities -> vertex radiosities, for Gouraud shading (Cohen & Greenberg 1985).

A vertex takes the area-weighted mean radiosity of the patches around it -- but only of the
patches in the same smoothing group, so a crease or a material edge stays sharp: the vertex
is split, one copy per group that meets there. A group is a planar region (coplanar,
connected, one material), joined with the other regions of the same B-rep face: the facets
of a curved surface shade smoothly, as the surface they stand for. A vertex on a group's
boundary is averaged over the group's own patches beside it, so its edges show its own light
and do not go dark towards an unlit neighbour.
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
    region = np.broadcast_to(smoothing_groups(patches)[:, None], corners.shape)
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


def smoothing_groups(patches: Patches) -> np.ndarray:
    """(n,) int: each patch's smoothing group -- its region, joined with every region that
    shares a B-rep face with it (the facets of one curved face)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    regions = np.unique(patches.region, return_inverse=True)[1].ravel()
    known = patches.source_face >= 0
    faces = np.unique(patches.source_face[known], return_inverse=True)[1].ravel()
    r = regions.max() + 1
    # a graph of regions and faces, an edge wherever a patch lies in both
    edges = coo_matrix((np.ones(known.sum()), (regions[known], r + faces)),
                       shape=(r + faces.max() + 1 if len(faces) else r,) * 2)
    return connected_components(edges, directed=False)[1][regions]
