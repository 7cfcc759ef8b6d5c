"""What can stand between two patches: the scene's connected surfaces, sorted by shape.

The patches fall into connected surfaces (patches sharing corners). Each is one of:

* a **convex solid**: closed, every patch on the boundary of the convex hull and facing out
  (a box, a faceted sphere or cylinder). Its shadow from a point is exactly the union of its
  faces that face the point, and those never overlap: :mod:`prosim.formfactors.nishita`
  integrates it in closed form.
* a **convex enclosure**: every patch faces in and the whole scene lies in front of every
  one of them (a box room, open or closed). Nothing inside it is ever hidden by it.
* **other**: anything else (a table made of a top and legs, an L-shaped room); callers fall
  back to shadow rays where one of these may block.

A pair of patches is tested against a surface's convex hull with a few separating axes
(its normals, the coordinate axes, the pair's direction crossed with them): conservative
(a surface may pass and still not block), cheap, and it removes nearly every pair that
nothing can block.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import ConvexHull, QhullError

from ..records import Patches
from .geometry import patch_geometry


@dataclass(frozen=True)
class ConvexSolid:
    """One convex solid: its planar faces, (f, k, 3) counter-clockwise from outside (padded by
    repeating the last corner), their outward normals (f, 3), centroids (f, 3) and radii
    (f,); its edges (e, 2, 3) and the two faces each joins (e, 2); its hull corners (c, 3)
    and a point inside it (3,); and the patches it is made of."""

    faces: np.ndarray
    normals: np.ndarray
    centroids: np.ndarray
    radii: np.ndarray
    edges: np.ndarray
    edge_faces: np.ndarray
    corners: np.ndarray
    centre: np.ndarray
    patches: np.ndarray


@dataclass(frozen=True)
class Occluders:
    """The scene's surfaces, sorted (see the module docstring).

    Attributes
    ----------
    component : (n,) int
        The connected surface each patch belongs to.
    convex : list of ConvexSolid
    convex_of_component : dict
        Component index -> index into ``convex``.
    other : list of (c, 3) float
        Hull corners of every surface that is neither a convex solid nor an enclosure.
    other_components : list of int
    """

    component: np.ndarray
    convex: list
    convex_of_component: dict
    other: list
    other_components: list

    @classmethod
    def of(cls, patches: Patches) -> "Occluders":
        """The (cached) classification of ``patches``."""
        from .base import cached_on
        return cached_on(patches, "occluders", _classify)


def _classify(patches: Patches) -> Occluders:
    n = patches.n
    corners = patches.corners
    rows = np.repeat(np.arange(n), 4)
    cols = corners.ravel()
    live = cols >= 0
    incidence = coo_matrix((np.ones(live.sum()), (rows[live], cols[live])),
                           shape=(n, len(patches.vertices))).tocsr()
    count, component = connected_components(incidence @ incidence.T, directed=False)
    scale = float(np.ptp(patches.vertices, axis=0).max())
    eps = 1e-9 * scale
    convex, convex_of, other, other_components = [], {}, [], []
    for c in range(count):
        members = np.flatnonzero(component == c)
        points = patches.vertices[np.unique(corners[members][corners[members] >= 0])]
        if _heights(patches.vertices, patches, members)[0] >= -eps:
            continue     # an enclosure: the whole scene is in front of every patch of it
        hull = _hull(points)
        solid = None
        if _heights(points, patches, members)[1] <= eps and hull is not None and \
                abs(hull.area - patches.areas[members].sum()) <= 1e-9 * hull.area:
            solid = _convex_solid(patches, members, points[hull.vertices], scale)
        if solid is not None:
            convex_of[c] = len(convex)
            convex.append(solid)
        else:
            other.append(points if hull is None else points[hull.vertices])
            other_components.append(c)
    return Occluders(component, convex, convex_of, other, other_components)


def _heights(points, patches, members, block=256):
    """(lowest, highest) height of the points over the planes of the given patches, in
    blocks of patches (a large room has too many points and planes for one array)."""
    low, high = np.inf, -np.inf
    for start in range(0, len(members), block):
        sel = members[start:start + block]
        offsets = np.einsum("px,px->p", patches.normals[sel], patches.centroids[sel])
        h = points @ patches.normals[sel].T - offsets
        low, high = min(low, float(h.min())), max(high, float(h.max()))
    return low, high


def _hull(points):
    try:
        return ConvexHull(points)
    except (QhullError, ValueError):  # flat or too few points: not a solid
        return None


def _convex_solid(patches, members, hull_corners, scale) -> ConvexSolid | None:
    """Group a convex solid's patches into its planar faces, each as one convex polygon
    (None if the faces do not close up edge to edge)."""
    normals = patches.normals[members]
    offsets = np.einsum("px,px->p", normals, patches.centroids[members]) / scale
    key = np.round(np.concatenate([normals, offsets[:, None]], axis=1) * 1e6).astype(np.int64)
    _, face_of = np.unique(key, axis=0, return_inverse=True)
    polygons, face_normals = [], []
    for f in range(face_of.max() + 1):
        sel = members[face_of.ravel() == f]
        normal = patches.normals[sel[0]]
        pts = patches.vertices[np.unique(patches.corners[sel][patches.corners[sel] >= 0])]
        polygons.append(_face_polygon(pts, normal))
        face_normals.append(normal)
    k = max(len(p) for p in polygons)
    faces = np.stack([np.concatenate([p, np.repeat(p[-1:], k - len(p), axis=0)]) for p in polygons])
    centroids = np.stack([p.mean(axis=0) for p in polygons])
    radii = np.array([np.linalg.norm(p - c, axis=1).max() for p, c in zip(polygons, centroids)])
    edges = _edges(polygons, scale)
    if edges is None:
        return None
    return ConvexSolid(faces, np.array(face_normals), centroids, radii, *edges,
                       hull_corners, hull_corners.mean(axis=0), members)


def _edges(polygons, scale):
    """The edges of a closed solid's faces, each once, (e, 2, 3), with the two faces that
    meet there (e, 2); None if some edge does not join exactly two faces."""
    sides = {}
    for f, polygon in enumerate(polygons):
        for start, end in zip(polygon, np.roll(polygon, -1, axis=0)):
            key = tuple(sorted(tuple(np.round(p / scale * 1e9).astype(np.int64)) for p in (start, end)))
            sides.setdefault(key, []).append((f, start, end))
    if any(len(s) != 2 for s in sides.values()):
        return None
    edges = np.array([[s[0][1], s[0][2]] for s in sides.values()])
    return edges, np.array([[s[0][0], s[1][0]] for s in sides.values()])


def _face_polygon(points, normal):
    """The convex polygon (k, 3) spanned by coplanar points, counter-clockwise about
    ``normal``, without the points along its edges."""
    from .sampling import tangent_frames

    frame = tangent_frames(normal[None])[0]
    uv = (points - points.mean(axis=0)) @ frame[:2].T
    hull = ConvexHull(uv)
    return points[hull.vertices]  # qhull gives 2-D hulls counter-clockwise


def may_block(corners: np.ndarray, patches: Patches, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """(b,) bool: whether a convex body with these hull corners may meet the convex hull of
    each pair of patches i, j (False only where a separating axis proves it does not).

    The cheap tests go first, each on the pairs the one before left: the body's bounding
    ball against the capsule round the segment between the patches' centroids (which holds
    their hull), the bounding boxes, then the patches' normals and the pair's direction
    crossed with the coordinate axes.

    Parameters
    ----------
    corners : (c, 3) float
    i, j : (b,) int
    """
    geo = patch_geometry(patches)
    centre = corners.mean(axis=0)
    radius = np.linalg.norm(corners - centre, axis=1).max()
    mid_i, mid_j = patches.centroids[i], patches.centroids[j]
    direction = mid_j - mid_i
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.einsum("bx,bx->b", centre - mid_i, direction) / np.einsum("bx,bx->b", direction, direction)
    t = np.clip(np.nan_to_num(t), 0.0, 1.0)
    gap = np.linalg.norm(mid_i + t[:, None] * direction - centre, axis=1)
    out = gap <= radius + np.maximum(geo.radius[i], geo.radius[j])
    live = np.flatnonzero(out)
    i, j, direction = i[live], j[live], direction[live]
    apart = ((np.minimum(geo.low[i], geo.low[j]) >= corners.max(axis=0)) |
             (np.maximum(geo.high[i], geo.high[j]) <= corners.min(axis=0))).any(axis=1)
    out[live[apart]] = False
    live, i, j, direction = live[~apart], i[~apart], j[~apart], direction[~apart]
    pair = np.concatenate([geo.coordinates[:, :, i], geo.coordinates[:, :, j]], axis=1)  # (3, 8, l)
    axes = [patches.normals[i], patches.normals[j]]
    for k in range(3):
        unit = np.zeros(3)
        unit[k] = 1
        axes.append(np.cross(direction, unit))
    for axis in axes:
        on_pair = pair[0] * axis[:, 0] + pair[1] * axis[:, 1] + pair[2] * axis[:, 2]
        on_body = corners @ axis.T                                      # (c, l)
        apart = (on_body.min(axis=0) >= on_pair.max(axis=0)) | \
            (on_body.max(axis=0) <= on_pair.min(axis=0))
        # an axis of zero length (the direction along a coordinate axis) proves nothing
        out[live[apart & ((axis * axis).sum(axis=1) > 1e-24)]] = False
    return out
