"""What can stand between two patches: the scene's surfaces, sorted by shape.

* **Enclosure patches** have the whole scene in front of their plane (the walls, floor and
  ceiling of a box room, open or closed; either of two facing plates). A segment between
  two points of the scene never crosses such a plane, so they never block anything.
* The other patches fall into connected surfaces (patches sharing corners). A **convex
  solid** is one whose patches all lie on its convex hull, facing out, where every part of
  the hull they do not cover lies in a plane with the whole scene on the hull's side: a
  closed box or faceted ball; a box standing on the floor or a lamp set into the ceiling,
  open where it meets the room. No segment between points of the scene can pass through the
  open part, so the solid blocks exactly as its hull does. Seen from a point, a convex
  solid's shadow is a cone through its silhouette: :mod:`prosim.formfactors.nishita`
  integrates it in closed form.
* **Other** surfaces (a table made of a top and legs, two boxes stacked, a thin
  transparent sheet) are kept as their hull corners; callers fall back to shadow rays where
  one of these may block.

A pair of patches is tested against a surface's convex hull with a few separating axes
(:func:`may_block`): conservative (a surface may pass and still not block), cheap, and it
removes nearly every pair that nothing can block.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import ConvexHull, QhullError

from ..records import Patches
from .base import cached_on
from .geometry import patch_geometry
from .sampling import tangent_frames


@dataclass(frozen=True)
class ConvexSolid:
    """One convex solid: its planar faces, (f, k, 3) counter-clockwise from outside (padded by
    repeating the last corner), their outward normals (f, 3), centroids (f, 3) and radii
    (f,), and the planes' offsets normal . centroid (f,); its edges (e, 2, 3) and the two
    faces each joins (e, 2); its hull corners (c, 3) and a point inside it (3,); and the
    patches it is made of."""

    faces: np.ndarray
    normals: np.ndarray
    centroids: np.ndarray
    offsets: np.ndarray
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
    solid_of : (n,) int
        The index into ``convex`` of the solid each patch belongs to, -1 for none.
    convex : list of ConvexSolid
    other : list of (c, 3) float
        Hull corners of every surface that is neither a convex solid nor enclosure patches.
    """

    solid_of: np.ndarray
    convex: list
    other: list

    @classmethod
    def of(cls, patches: Patches) -> "Occluders":
        """The (cached) classification of ``patches``."""
        return cached_on(patches, "occluders", _classify)


def _classify(patches: Patches) -> Occluders:
    n = patches.n
    geo = patch_geometry(patches)
    scale = geo.scale
    eps = 1e-9 * scale
    # the scene's extreme points decide which planes have all of it on one side
    hull = _hull(patches.vertices)
    scene = patches.vertices if hull is None else patches.vertices[hull.vertices]
    lowest = np.concatenate([(scene @ patches.normals[k:k + 4096].T).min(axis=0)
                             for k in range(0, n, 4096)]) - geo.offsets    # (n,), in blocks
    blocking = np.flatnonzero(lowest < -eps)
    corners = patches.corners[blocking]
    rows = np.repeat(np.arange(len(blocking)), 4)
    cols = corners.ravel()
    live = cols >= 0
    incidence = coo_matrix((np.ones(live.sum()), (rows[live], cols[live])),
                           shape=(len(blocking), len(patches.vertices))).tocsr()
    count, component = connected_components(incidence @ incidence.T, directed=False)
    solid_of = np.full(n, -1)
    convex, other = [], []
    for c in range(count):
        members = blocking[component == c]
        points = patches.vertices[np.unique(patches.corners[members][patches.corners[members] >= 0])]
        hull = _hull(points)
        solid = None
        if hull is not None and _heights(points, patches, members)[1] <= eps:
            solid = _convex_solid(patches, members, points, hull, scene, scale)
        if solid is not None:
            solid_of[members] = len(convex)
            convex.append(solid)
        else:
            other.append(points if hull is None else points[hull.vertices])
    return Occluders(solid_of, convex, other)


def _heights(points, patches, members, block=256):
    """(lowest, highest) height of the points over the planes of the given patches, in
    blocks of patches (a large room has too many points and planes for one array)."""
    low, high = np.inf, -np.inf
    for start in range(0, len(members), block):
        sel = members[start:start + block]
        h = points @ patches.normals[sel].T - patch_geometry(patches).offsets[sel]
        low, high = min(low, float(h.min())), max(high, float(h.max()))
    return low, high


def _hull(points):
    try:
        return ConvexHull(points)
    except (QhullError, ValueError):  # flat or too few points: not a solid
        return None


def _convex_solid(patches, members, points, hull, scene, scale) -> ConvexSolid | None:
    """The convex solid spanned by a surface whose patches lie on its hull, facing out:
    the hull's planar faces, each one convex polygon. None where the patches leave part of
    a face uncovered whose plane does not have the whole scene (``scene``, (s, 3)) on the
    hull's side, or where the faces do not close up edge to edge."""
    eps = 1e-9 * scale
    key = np.round(hull.equations / np.array([1, 1, 1, scale]) * 1e6).astype(np.int64)
    _, face_of = np.unique(key, axis=0, return_inverse=True)
    face_of = face_of.ravel()
    patch_offsets = patch_geometry(patches).offsets[members]
    polygons, normals = [], []
    for f in range(face_of.max() + 1):
        facets = np.flatnonzero(face_of == f)
        normal, offset = hull.equations[facets[0], :3], -hull.equations[facets[0], 3]
        polygon = _face_polygon(points[np.unique(hull.simplices[facets])], normal)
        on_face = (np.abs(patch_offsets - offset) <= eps) & (patches.normals[members] @ normal > 1 - 1e-9)
        covered = patches.areas[members[on_face]].sum()
        if covered < _area(polygon, normal) * (1 - 1e-9) and (scene @ normal - offset).max() > eps:
            return None        # an opening that lines of sight could pass through
        polygons.append(polygon)
        normals.append(normal)
    k = max(len(p) for p in polygons)
    faces = np.stack([np.concatenate([p, np.repeat(p[-1:], k - len(p), axis=0)]) for p in polygons])
    centroids = np.stack([p.mean(axis=0) for p in polygons])
    radii = np.array([np.linalg.norm(p - c, axis=1).max() for p, c in zip(polygons, centroids)])
    edges = _edges(polygons, scale)
    if edges is None:
        return None
    corners = points[hull.vertices]
    normals = np.array(normals)
    offsets = np.einsum("fx,fx->f", normals, centroids)
    return ConvexSolid(faces, normals, centroids, offsets, radii, *edges, corners,
                       corners.mean(axis=0), members)


def _area(polygon, normal):
    """The area of a planar polygon (k, 3) counter-clockwise about ``normal``."""
    return 0.5 * float(np.cross(polygon, np.roll(polygon, -1, axis=0)).sum(axis=0) @ normal)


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
