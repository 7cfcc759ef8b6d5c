"""Smoothing groups, and per-patch values carried to their vertices: what Gouraud shading
interpolates (Cohen & Greenberg 1985), what adaptive subdivision compares neighbours within.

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

from ..errors import MeshError
from ..geometry import corner_edges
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
        raise MeshError(f"vertex_radiosity needs one row per patch: got shape {values.shape} "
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
    points = patches.vertices[unique[:, 0]]
    _pin_t_vertices(points, unique[:, 1], split, vertex_values)
    return points, split, vertex_values


def _pin_t_vertices(points, group, corners, values, passes: int = 64) -> None:
    """Give every T-vertex (a corner of some patches lying inside an edge of another of its
    group, where a subdivided element meets a whole one) the value interpolated along that
    edge, in place: both sides then shade alike along it and no crack shows. A T-vertex's
    edge ends may be T-vertices themselves (elements split twice beside a whole one), so
    the interpolation is repeated until nothing changes; it settles within the depth."""
    from scipy.spatial import cKDTree

    edges = np.unique(np.sort(corner_edges(corners)[corners >= 0], axis=1), axis=0)
    a, b = points[edges[:, 0]], points[edges[:, 1]]
    length = np.linalg.norm(b - a, axis=1)
    near = cKDTree(points).query_ball_point((a + b) / 2, length / 2 * (1 + 1e-9))
    edge = np.repeat(np.arange(len(edges)), [len(c) for c in near])
    if not len(edge):
        return
    v = np.concatenate(near).astype(int)
    t = np.einsum("ij,ij->i", points[v] - a[edge], b[edge] - a[edge]) / length[edge] ** 2
    off = np.linalg.norm(points[v] - a[edge] - t[:, None] * (b[edge] - a[edge]), axis=1)
    inside = (t > 1e-9) & (t < 1 - 1e-9) & (off <= 1e-7 * length[edge]) & \
        (group[v] == group[edges[edge, 0]])
    pinned, first = np.unique(v[inside], return_index=True)
    if not len(pinned):
        return
    ends, t = edges[edge[inside][first]], t[inside][first][:, None]
    for _ in range(passes):
        new = (1 - t) * values[ends[:, 0]] + t * values[ends[:, 1]]
        if np.allclose(new, values[pinned], rtol=1e-14, atol=0):
            break
        values[pinned] = new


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


def shaded_values(patches: Patches, values: np.ndarray, which: np.ndarray,
                  points: np.ndarray) -> np.ndarray:
    """What Gouraud shading shows at points on the patches: the vertex values (from
    :func:`vertex_radiosity`) interpolated bilinearly over a quad, linearly over a triangle.

    Parameters
    ----------
    patches : Patches
    values : (n, k) float
        Per-patch values.
    which : (p,) int
        The patch each point lies on.
    points : (p, 3) float
        Points on those patches.

    Returns
    -------
    (p, k) float
    """
    _, corners, vertex_values = vertex_radiosity(patches, values)
    which = np.asarray(which)
    vertices = patches.vertices[np.maximum(patches.corners[which], 0)]      # (p, 4, 3)
    u, v = _local_coordinates(vertices, patches.corners[which, 3] >= 0, np.asarray(points))
    at = vertex_values[np.maximum(corners[which], 0)]                        # (p, 4, k)
    quad = ((1 - u) * (1 - v))[:, None] * at[:, 0] + (u * (1 - v))[:, None] * at[:, 1] + \
        (u * v)[:, None] * at[:, 2] + ((1 - u) * v)[:, None] * at[:, 3]
    triangle = (1 - u - v)[:, None] * at[:, 0] + u[:, None] * at[:, 1] + v[:, None] * at[:, 2]
    return np.where((patches.corners[which, 3] >= 0)[:, None], quad, triangle)


def _local_coordinates(vertices, is_quad, points, iterations: int = 12):
    """(u, v) of points in their polygons: barycentric for triangles (corners 0, 1, 2), the
    inverse of the bilinear map for quads, by Newton's method from the centre (the maps of
    convex quads are one-to-one, and Newton settles in a few steps)."""
    a, b, c, d = (vertices[:, k] for k in range(4))
    e1, e2 = b - a, np.where(is_quad[:, None], d - a, c - a)
    # least squares in the polygon's plane: solve [e1 e2] (u, v) = x - a (- uv cross term)
    u = np.where(is_quad, 0.5, 1 / 3)
    v = u.copy()
    cross = np.where(is_quad[:, None], a - b + c - d, 0.0)
    for _ in range(iterations):
        residual = a + u[:, None] * e1 + v[:, None] * e2 + (u * v)[:, None] * cross - points
        ju, jv = e1 + v[:, None] * cross, e2 + u[:, None] * cross
        guu, guv, gvv = (ju * ju).sum(1), (ju * jv).sum(1), (jv * jv).sum(1)
        ru, rv = (ju * residual).sum(1), (jv * residual).sum(1)
        det = guu * gvv - guv ** 2
        u = u - (gvv * ru - guv * rv) / det
        v = v - (guu * rv - guv * ru) / det
    return u, v
