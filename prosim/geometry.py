"""Polygon geometry, mesh topology and mesh quality on plain arrays, and one union-find.

Shared helpers below every stage (scene, patches, form factors and render use them alike);
they know nothing of the records. A polygon mesh is the layout of :class:`prosim.Patches`:

``vertices : (v, 3) float``
    Points, shared by neighbouring polygons.
``corners : (n, 4) int``
    Vertex indices of triangles and planar quads, counter-clockwise seen from the side the
    normal points to; the 4th is -1 for a triangle.
"""
from __future__ import annotations

import numpy as np

from .errors import MeshError

__all__ = ["union_find", "merge_close_points", "check_polygon", "newell_normal",
           "plane_coordinates", "is_convex", "split_quads", "polygon_geometry",
           "corner_edges", "polygon_edges", "vertex_polygons", "open_edges",
           "triangle_angles", "quad_aspect_ratios", "mesh_quality"]


# ---- sets ------------------------------------------------------------------------------
def union_find(count: int, pairs) -> np.ndarray:
    """The connected components of ``count`` items joined by ``pairs``.

    Vectorised union-find: each round hooks every root to the smallest root it is paired
    with, then compresses the paths; the number of sets at least halves per round.

    Parameters
    ----------
    count : int
        Number of items, ``0 .. count - 1``.
    pairs : (k, 2) int
        Items to join; may be empty and may repeat or pair an item with itself.

    Returns
    -------
    roots : (count,) int
        For every item, the smallest item of its set: ``roots[i] == roots[j]`` exactly when
        ``i`` and ``j`` are connected, and ``np.unique(roots, return_inverse=True)`` numbers
        the sets in the order of their first item.
    """
    roots = np.arange(count)
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    a, b = pairs[:, 0], pairs[:, 1]
    # invariant: roots[i] <= i lies in i's set, and after compression roots[roots] == roots
    while True:
        ra, rb = roots[a], roots[b]
        apart = ra != rb
        if not apart.any():
            return roots
        np.minimum.at(roots, np.maximum(ra, rb)[apart], np.minimum(ra, rb)[apart])
        while True:
            jumped = roots[roots]
            if np.array_equal(jumped, roots):
                break
            roots = jumped


# ---- points and polygons -----------------------------------------------------------------
def merge_close_points(points: np.ndarray, relative_tolerance: float = 1e-9):
    """Merge points closer than ``relative_tolerance`` x the bounding-box size.

    Points are merged transitively (a chain of close points becomes one), each group into its
    first point.

    Parameters
    ----------
    points : (p, 3) float
    relative_tolerance : float
        Relative to the largest bounding-box side, or to 1 if that is smaller.

    Returns
    -------
    unique : (u, 3) float
        The first point of each group, in the order of the groups' first points.
    inverse : (p,) int
        ``unique[inverse]`` ~ ``points``.
    """
    from scipy.spatial import cKDTree

    points = np.asarray(points, dtype=float)
    scale = max(1.0, float(np.ptp(points, axis=0).max())) if len(points) else 1.0
    pairs = cKDTree(points).query_pairs(relative_tolerance * scale, output_type="ndarray")
    keep, inverse = np.unique(union_find(len(points), pairs), return_inverse=True)
    return points[keep], inverse.ravel()


def check_polygon(index: int, polygon, planarity_tolerance: float) -> np.ndarray:
    """A planar polygon as a float array, or a MeshError saying what is wrong.

    Parameters
    ----------
    index : int
        The polygon's number, for the message.
    polygon : (k, 3) float, k >= 3
    planarity_tolerance : float
        Largest distance of a corner from the polygon's plane, relative to its size.

    Returns
    -------
    (k, 3) float
    """
    p = np.asarray(polygon, dtype=float)
    if p.ndim != 2 or p.shape[1] != 3 or len(p) < 3:
        raise MeshError(f"polygon {index} has shape {p.shape}; give (k, 3) corners, k >= 3")
    if not np.all(np.isfinite(p)):
        raise MeshError(f"polygon {index} has non-finite coordinates {p.tolist()}")
    normal = newell_normal(p)
    length = np.linalg.norm(normal)
    if length == 0:
        raise MeshError(f"polygon {index} has zero area (corners {p.tolist()}): they lie "
                        "in a line, or its outline crosses itself; remove it, or give its "
                        "corners in order around its outline")
    if len(p) > 3:
        off = np.abs((p - p.mean(axis=0)) @ (normal / length)).max()
        if off > planarity_tolerance * np.ptp(p, axis=0).max():
            raise MeshError(f"polygon {index} is not planar: a corner is {off:.3g} off "
                            "its plane; split it into planar pieces (triangles are)")
    return p


def newell_normal(polygon: np.ndarray) -> np.ndarray:
    """(3,) float: twice the vector area of a (k, 3) polygon (Newell's method), along its
    normal by the right-hand rule; right for non-convex polygons too."""
    nxt = np.roll(polygon, -1, axis=0)
    return np.cross(polygon, nxt).sum(axis=0)


def plane_coordinates(polygon: np.ndarray) -> np.ndarray:
    """(k, 2) float: a planar (k, 3) polygon in a frame of its plane whose third axis is its
    normal, so that it runs counter-clockwise there."""
    normal = newell_normal(polygon)
    normal = normal / np.linalg.norm(normal)
    u = polygon[np.argmax(np.linalg.norm(polygon - polygon[0], axis=1))] - polygon[0]
    u = u - (u @ normal) * normal
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    return (polygon - polygon[0]) @ np.stack([u, v], axis=1)


def is_convex(polygon: np.ndarray) -> bool:
    """Whether a planar (k, 3) polygon turns left at every corner (about its normal)."""
    flat = plane_coordinates(polygon)
    edge = np.roll(flat, -1, axis=0) - flat
    after = np.roll(edge, -1, axis=0)
    turn = edge[:, 0] * after[:, 1] - edge[:, 1] * after[:, 0]
    return bool(np.all(turn > -1e-12 * np.abs(turn).max()))


def split_quads(corners: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(t, 3) int triangles of (n, 4) corners (-1 fourth for a triangle), quads split along
    0-2 as :func:`polygon_geometry` takes them, and (t,) int the polygon of each."""
    quad = corners[:, 3] >= 0
    return (np.concatenate([corners[:, :3], corners[quad][:, [0, 2, 3]]]),
            np.concatenate([np.arange(len(corners)), np.flatnonzero(quad)]))


def polygon_geometry(vertices: np.ndarray, corners: np.ndarray):
    """Unit normals, areas and area centroids of triangles and planar quads.

    A quad is taken as the two triangles (0, 1, 2) and (0, 2, 3).

    Parameters
    ----------
    vertices : (v, 3) float
    corners : (n, 4) int

    Returns
    -------
    normals : (n, 3) float
        Unit normals (right-handed around the corners); zero-area polygons keep a zero vector.
    areas : (n,) float
    centroids : (n, 3) float
    """
    a = vertices[corners[:, 0]]
    b = vertices[corners[:, 1]]
    c = vertices[corners[:, 2]]
    quad = corners[:, 3] >= 0
    d = np.where(quad[:, None], vertices[np.maximum(corners[:, 3], 0)], c)
    n1 = 0.5 * np.cross(b - a, c - a)
    n2 = 0.5 * np.cross(c - a, d - a)
    area_vec = n1 + n2
    areas = np.linalg.norm(area_vec, axis=1)
    normals = area_vec / np.where(areas > 0, areas, 1.0)[:, None]
    a1 = np.einsum("ij,ij->i", n1, normals)
    a2 = np.einsum("ij,ij->i", n2, normals)
    tot = np.where(a1 + a2 != 0, a1 + a2, 1.0)
    centroids = ((a + b + c) / 3 * a1[:, None] + (a + c + d) / 3 * a2[:, None]) / tot[:, None]
    return normals, areas, centroids


# ---- mesh topology -----------------------------------------------------------------------
def corner_edges(corners: np.ndarray) -> np.ndarray:
    """Each polygon's edges (corner k, the corner after it), padded to four.

    Parameters
    ----------
    corners : (n, 4) int

    Returns
    -------
    (n, 4, 2) int
        A triangle's third corner wraps to its first; its fourth "edge" is (-1, first):
        drop it with ``corners >= 0``.
    """
    following = np.roll(corners, -1, axis=1)
    following = np.where(following >= 0, following, corners[:, :1])
    return np.stack([corners, following], axis=-1)


def polygon_edges(corners: np.ndarray) -> np.ndarray:
    """(e, 2) int: every directed polygon edge (a, b), in polygon order, from (n, 4) corners."""
    return corner_edges(corners)[corners >= 0]


def vertex_polygons(corners: np.ndarray, vertex_count: int) -> tuple[np.ndarray, np.ndarray]:
    """Vertex-to-polygon adjacency in CSR form.

    Parameters
    ----------
    corners : (n, 4) int
    vertex_count : int
        v, the number of vertices.

    Returns
    -------
    offsets : (v + 1,) int
    polygons : (offsets[-1],) int
        ``polygons[offsets[k]:offsets[k + 1]]`` are the polygons that use vertex k, ascending.
    """
    polygon_of = np.repeat(np.arange(len(corners)), 4)
    flat = corners.ravel()
    keep = flat >= 0
    flat, polygon_of = flat[keep], polygon_of[keep]
    order = np.argsort(flat, kind="stable")
    counts = np.bincount(flat, minlength=vertex_count)
    offsets = np.concatenate([[0], np.cumsum(counts)])
    return offsets, polygon_of[order]


def open_edges(corners: np.ndarray, include=None) -> np.ndarray:
    """Edges not matched by exactly one opposite edge of another polygon.

    Parameters
    ----------
    corners : (n, 4) int
    include : (n,) bool, optional
        The polygons whose edges count (default all).

    Returns
    -------
    (k, 2) int
        The open (or non-manifold) edges as sorted vertex pairs, in lexicographic order.
    """
    edges = polygon_edges(corners)
    if include is not None:
        edges = edges[np.repeat(include, np.where(corners[:, 3] >= 0, 4, 3))]
    key = np.sort(edges, axis=1)
    uniq, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.ravel()
    forward = np.zeros(len(uniq), int)
    np.add.at(forward, inverse, (edges[:, 0] < edges[:, 1]).astype(int))
    ok = (counts == 2) & (forward == 1)
    return uniq[~ok]


# ---- mesh quality ------------------------------------------------------------------------
def triangle_angles(points: np.ndarray) -> np.ndarray:
    """(t, 3) float: the angles in degrees of triangles given as (t, 3, 3) corner positions."""
    out = []
    for i in range(3):
        a, b, c = points[:, i], points[:, (i + 1) % 3], points[:, (i + 2) % 3]
        u, v = b - a, c - a
        cos = np.einsum("ij,ij->i", u, v) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
        out.append(np.degrees(np.arccos(np.clip(cos, -1, 1))))
    return np.stack(out, axis=1)


def quad_aspect_ratios(points: np.ndarray) -> np.ndarray:
    """(q,) float: longest edge over shortest edge of quads given as (q, 4, 3) corners."""
    edges = np.linalg.norm(np.roll(points, -1, axis=1) - points, axis=2)
    return edges.max(axis=1) / edges.min(axis=1)


def mesh_quality(vertices: np.ndarray, corners: np.ndarray) -> dict:
    """Counts, min triangle angle, max quad aspect ratio and edge-length statistics.

    Parameters
    ----------
    vertices : (v, 3) float
    corners : (n, 4) int

    Returns
    -------
    dict
        ``patches``, ``triangles``, ``quads`` (int); ``min_triangle_angle`` (degrees) and
        ``max_quad_aspect`` (nan when there are none), ``max_edge``, ``mean_edge`` (float).
    """
    quad = corners[:, 3] >= 0
    tris = vertices[corners[~quad, :3]]
    quads = vertices[corners[quad]]
    edges = polygon_edges(corners)
    lengths = np.linalg.norm(vertices[edges[:, 1]] - vertices[edges[:, 0]], axis=1)
    return {
        "patches": int(len(corners)),
        "triangles": int((~quad).sum()),
        "quads": int(quad.sum()),
        "min_triangle_angle": float(triangle_angles(tris).min()) if len(tris) else float("nan"),
        "max_quad_aspect": float(quad_aspect_ratios(quads).max()) if len(quads) else float("nan"),
        "max_edge": float(lengths.max()),
        "mean_edge": float(lengths.mean()),
    }
