"""Form factors from elements to whole patches: what substructuring gathers with.

An element (a leaf of a patch's :class:`~prosim.patches.Hierarchy`) receives from whole
patches (Cohen, Greenberg, Immel & Brock 1986). Its factor to patch j is its row of form
factors to every element, summed over j's elements:

    F_ej = sum over elements k of patch j of F_ek,

so it does not depend on how the receiving patch is cut, and rows computed at one
subdivision stay valid at the next. Any registered method gives them, through the grouped
rows of its contract (:meth:`FormFactorMethod.rows` with ``columns=``: the hemicube sums its
cells into patches as it goes, the others' rows are summed after).

- :func:`element_factors`: F_ej, made exact where a patch is in plain view (Baum's hybrid);
- :func:`element_back_factors`: T_ej, from the backs of solid transmitting walls;
- :func:`emitter_factors`: exact factors from sample points of each element to the
  emitters, which the adaptive criteria read the direct light from.
"""
from __future__ import annotations

import numpy as np

from ..patches.hierarchy import Hierarchy
from . import get_method
from .base import cached_on
from .hybrid import visible_fraction
from .polygons import point_to_polygon
from .sampling import sample_points
from .visibility import Visibility

ROWS_PER_BLOCK = 64      # elements whose rows are computed at once (memory against overhead)


def element_factors(hierarchy: Hierarchy, method, rows=None,
                    exact_where_visible: bool = True, progress: bool = False,
                    exact_order: int = 0) -> np.ndarray:
    """(m, n) F_ej from elements (``rows``: leaf positions, default all) to whole patches.

    Each element's row comes from ``method`` (a name or a method) over all the elements,
    summed over each patch's. With ``exact_where_visible`` (Baum et al.'s hybrid, here
    between an element and a whole patch), where the patch is in plain view of the
    element's centre (shadow rays to its centre and inset corners all clear) and either
    emits or matters (F_ej > 1e-3 by the method or exactly), F_ej is Lambert's exact
    point-to-polygon factor instead; an emitting patch in front of the element takes it
    even when partly hidden, times the share of those five rays that are clear. The row's
    other entries are scaled to keep its sum. Without it, a hemicube's aliasing (a few per
    cent of F at resolution 32, a pattern that moves with each element's centre) would be
    most of what finer elements change: it is the noise the subdivision criterion would
    chase. ``progress``: a bar for each pass. ``exact_order``: the exact factor at the
    element's centre (0), or its area mean over a k x k Gauss rule of the element (k): where
    the factor is singular (an element touching a lamp that stands out of the ceiling), the
    centre's can be a third of the mean; references take the mean.
    """
    from tqdm import tqdm

    method = get_method(method)
    elements = hierarchy.elements()
    out = _summed_over_patches(hierarchy, elements, method, rows, back=False,
                               progress=f"element factors ({method.name})" if progress else None)
    if exact_where_visible:
        rows = np.arange(elements.n) if rows is None else np.asarray(rows)
        blocks = np.array_split(np.arange(len(rows)), max(1, len(rows) // ROWS_PER_BLOCK))
        for block in tqdm(blocks, desc="exact where in plain view", disable=not progress,
                          unit="block", leave=False):
            out[block] = _exact_where_visible(hierarchy.patches, elements, rows[block],
                                              out[block], exact_order)
    return out


def element_back_factors(hierarchy: Hierarchy, method, rows=None) -> np.ndarray:
    """(m, n) T_ej from the backs of elements (``rows``, default all) to whole patches:
    what passes through a solid transmitting wall (Rushmeier & Torrance 1987); 0 for
    elements of other patches (a sheet's side takes its twin's F instead)."""
    method = get_method(method)
    elements = hierarchy.elements()
    rows = np.arange(elements.n) if rows is None else np.asarray(rows)
    solid = solid_transmitters(hierarchy.patches)[hierarchy.patch[hierarchy.leaves][rows]]
    out = np.zeros((len(rows), hierarchy.patches.n))
    if solid.any():
        out[solid] = _summed_over_patches(hierarchy, elements, method, rows[solid], back=True)
    return out


def solid_transmitters(patches) -> np.ndarray:
    """(n,) bool: patches that transmit light and are not a sheet's side."""
    return (patches.transmittance.max(axis=1) > 0) & (patches.twin < 0)


def _summed_over_patches(hierarchy, elements, method, rows=None, back: bool = False,
                         progress: str | None = None) -> np.ndarray:
    """``method``'s rows (its back rows if ``back``) from elements ``rows`` over every
    element, summed over the elements of each patch: (len(rows), n). ``progress``: a bar
    with that title."""
    from tqdm import tqdm

    rows = np.arange(elements.n) if rows is None else np.asarray(rows)
    patch = hierarchy.patch[hierarchy.leaves]
    out = np.zeros((len(rows), hierarchy.patches.n))
    start = 0
    blocks = np.array_split(rows, max(1, len(rows) // ROWS_PER_BLOCK))
    for block in tqdm(blocks, desc=progress, disable=progress is None, unit="block",
                      leave=False):
        out[start:start + len(block)] = method.rows(elements, block, columns=patch, back=back)
        start += len(block)
    return out


def facing(points, normals, polygons, centres, polygon_normals, slack: float = 0.0):
    """bool, broadcast over the leading axes: each polygon (..., 4, 3, its centre and normal
    (..., 3)) faces the point (..., 3) and has a corner in front of the point's plane (by
    more than ``-slack``): only then can it send the point light."""
    ahead = np.einsum("...kx,...x->...k", polygons - points[..., None, :], normals)
    faces = np.einsum("...x,...x->...", points - centres, polygon_normals)
    return (faces > -slack) & (ahead.max(axis=-1) > -slack)


def _circumradii(patches) -> np.ndarray:
    """(n,) float: each patch's largest distance from its centroid to a corner."""
    corners = patches.vertices[np.maximum(patches.corners, 0)]              # (n, 4, 3)
    far = np.linalg.norm(corners - patches.centroids[:, None, :], axis=2)
    return np.where(patches.corners >= 0, far, 0.0).max(axis=1)


def _exact_where_visible(patches, elements, block, rows, order=0):
    """``rows`` (b, n) with the pairs that matter and are in plain view made exact (at the
    centres, or area means over an ``order`` x ``order`` Gauss rule)."""
    b, n = rows.shape
    emits = patches.emission.max(axis=1) > 0
    # every emitter (a small one far off may fall between a hemicube's cells, or fill one)
    # and whatever matters, by the method or exactly. The exact factor is computed only
    # where it can be over 0 and could be chosen: a patch that faces away from the element's
    # centre, or lies wholly behind its plane, gives 0; one of area A whose nearest point is
    # d away gives at most A / (pi d^2), so where that is under 1e-3 it matters only as an
    # emitter or by the method (most of a large scene, from any one element)
    centres, normal = elements.centroids[block], elements.normals[block]
    reach = cached_on(patches, "circumradii", _circumradii)
    d = np.maximum(np.linalg.norm(centres[:, None, :] - patches.centroids[None], axis=2)
                   - reach[None], 0.0)                                       # (b, n)
    with np.errstate(divide="ignore"):
        may_matter = patches.areas[None] > 1e-3 * np.pi * d ** 2
    tiny = 1e-12 * float(np.ptp(patches.vertices, axis=0).max())   # keep the borderline
    sends = facing(centres[:, None], normal[:, None], patches.polygons()[None],
                   patches.centroids[None], patches.normals[None], slack=tiny)
    r, j = np.nonzero(sends & (emits[None] | (rows > 1e-3) | may_matter))
    x, normal = centres[r], normal[r]
    exact = point_to_polygon(x, normal, patches.polygons(j))
    chosen = (exact > 0) & (emits[j] | (exact > 1e-3) | (rows[r, j] > 1e-3))
    r, j, x, normal, exact = r[chosen], j[chosen], x[chosen], normal[chosen], exact[chosen]
    if not len(r):
        return rows
    if order:
        points, weights = sample_points(elements, np.asarray(block)[r], order)     # (k, q, 3)
        q = points.shape[1]
        exact = (point_to_polygon(points.reshape(-1, 3), np.repeat(normal, q, axis=0),
                                  np.repeat(patches.polygons(j), q, axis=0)).reshape(-1, q)
                 * weights).sum(axis=1)
    seen = visible_fraction(patches, x, normal, j, 1, 1.0)[:, 0]
    # an emitter partly hidden takes the exact factor times the share of it in view (Baum's
    # hybrid): a hemicube gives a small lamp's patch seen past an edge a whole cell or none
    use = (seen == 1.0) | emits[j]
    r, j, exact = r[use], j[use], (exact * seen)[use]
    # the cells a method gave a small lamp too many (or too few) belong to what lies around
    # it: the rest of the row takes them up in proportion, so the row keeps its sum (1 in a
    # closed scene) and no light is lost or made
    made = np.zeros_like(rows)
    made[r, j] = exact
    replaced = np.zeros(rows.shape, bool)
    replaced[r, j] = True
    kept = np.where(replaced, 0.0, rows)
    left = kept.sum(axis=1)
    scale = np.divide(np.maximum(rows.sum(axis=1) - made.sum(axis=1), 0.0), left,
                      out=np.ones_like(left), where=left > 0)
    return made + kept * scale[:, None]


def emitter_factors(hierarchy: Hierarchy, rows=None, inset: float = 1e-2) -> np.ndarray:
    """(len(rows), 5, e) float32: form factors from sample points of elements (``rows``:
    leaf positions, default all) to the e emitting patches: at each element's centre
    (sample 0) and at its corners moved ``inset`` of the way towards it (samples 1-4; 0 for
    a triangle's fourth).

    Each is Lambert's exact point-to-polygon factor, if a shadow ray reaches the emitter's
    centre. The light straight from the emitters is what changes fastest (a lamp's falloff,
    a shadow's edge); these samples see it inside an element, where its neighbours'
    radiosities cannot (:func:`prosim.adaptive.criteria.direct_light`). Light that reaches
    a point only through a transmitting surface is not counted. 20 bytes per element and
    emitting patch."""
    patches = hierarchy.patches
    elements = hierarchy.elements()
    rows = np.arange(elements.n) if rows is None else np.asarray(rows)
    emitters = np.flatnonzero(patches.emission.max(axis=1) > 0)
    out = np.zeros((len(rows) * 5, len(emitters)), np.float32)
    if not len(rows) or not len(emitters):
        return out.reshape(len(rows), 5, len(emitters))
    centre = elements.centroids[rows][:, None]                              # (r, 1, 3)
    corners = elements.polygons(rows)                                        # (r, 4, 3)
    points = np.concatenate([centre, corners + inset * (centre - corners)], axis=1)
    normals = np.repeat(elements.normals[rows][:, None], 5, axis=1)
    points, normals = points.reshape(-1, 3), normals.reshape(-1, 3)
    visibility = Visibility.of(patches)
    polygons = patches.polygons(emitters)
    centres, facing_way = patches.centroids[emitters], patches.normals[emitters]
    aim = centres + visibility.offset * facing_way
    for block in np.array_split(np.arange(len(points)),
                                max(1, len(points) * len(emitters) // 200_000)):
        p = np.repeat(block, len(emitters))
        e = np.tile(np.arange(len(emitters)), len(block))
        keep = facing(points[p], normals[p], polygons[e], centres[e], facing_way[e])
        p, e = p[keep], e[keep]
        factor = point_to_polygon(points[p], normals[p], polygons[e])
        seen = factor > 0
        p, e, factor = p[seen], e[seen], factor[seen]
        clear = visibility.unblocked(points[p] + visibility.offset * normals[p], aim[e])
        out[p[clear], e[clear]] = factor[clear]
    out = out.reshape(len(rows), 5, len(emitters))
    out[:, 1:][elements.corners[rows] < 0] = 0.0
    return out
