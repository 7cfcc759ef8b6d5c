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


@dataclass(frozen=True)
class ConvexSolid:
    """One convex solid: its planar faces, (f, k, 3) counter-clockwise from outside (padded by
    repeating the last corner), their outward normals (f, 3), centroids (f, 3) and radii
    (f,); its hull corners (c, 3); and the patches it is made of."""

    faces: np.ndarray
    normals: np.ndarray
    centroids: np.ndarray
    radii: np.ndarray
    corners: np.ndarray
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
        if _heights(points, patches, members)[1] <= eps and hull is not None and \
                abs(hull.area - patches.areas[members].sum()) <= 1e-9 * hull.area:
            convex_of[c] = len(convex)
            convex.append(_convex_solid(patches, members, points[hull.vertices], scale))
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


def _convex_solid(patches, members, hull_corners, scale) -> ConvexSolid:
    """Group a convex solid's patches into its planar faces, each as one convex polygon."""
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
    return ConvexSolid(faces, np.array(face_normals), centroids, radii, hull_corners, members)


def _face_polygon(points, normal):
    """The convex polygon (k, 3) spanned by coplanar points, counter-clockwise about
    ``normal``, without the points along its edges."""
    from .sampling import tangent_frames

    frame = tangent_frames(normal[None])[0]
    uv = (points - points.mean(axis=0)) @ frame[:2].T
    hull = ConvexHull(uv)
    return points[hull.vertices]  # qhull gives 2-D hulls counter-clockwise


def may_block(corners: np.ndarray, poly_i: np.ndarray, poly_j: np.ndarray,
              normal_i: np.ndarray, normal_j: np.ndarray) -> np.ndarray:
    """(b,) bool: whether a convex body with these hull corners may meet the convex hull of
    each pair of patches (False only where a separating axis proves it does not).

    Parameters
    ----------
    corners : (c, 3) float
    poly_i, poly_j : (b, 4, 3) float
    normal_i, normal_j : (b, 3) float
    """
    pair = np.concatenate([poly_i, poly_j], axis=1)                    # (b, 8, 3)
    direction = poly_j.mean(axis=1) - poly_i.mean(axis=1)
    axes = [normal_i, normal_j]
    for k in range(3):
        unit = np.zeros(3)
        unit[k] = 1
        axes.append(np.broadcast_to(unit, normal_i.shape))
        axes.append(np.cross(direction, unit))
    out = np.ones(len(poly_i), bool)
    for axis in axes:
        on_pair = np.einsum("bvx,bx->bv", pair, axis)
        on_body = axis @ corners.T                                     # (b, c)
        apart = (on_body.min(axis=1) >= on_pair.max(axis=1)) | \
            (on_body.max(axis=1) <= on_pair.min(axis=1))
        # an axis of zero length (the direction along a coordinate axis) proves nothing
        out &= ~(apart & (np.einsum("bx,bx->b", axis, axis) > 1e-24))
    return out
