"""Substructuring (Cohen, Greenberg, Immel & Brock 1986): patches shoot, elements receive.

The patches' system is solved with factors gathered from the elements',

    F_ij = sum over elements e of patch i of (A_e / A_i) F_ej,

and each element then takes its radiosity from the patches' in one gather,

    B_e = E_e + rho_e sum_j F_ej B_j    (+ tau_e sum_j F_twin(e) j B_j on a sheet),

so a patch's radiosity is exactly the area-weighted mean of its elements' (the hierarchy's
consistency), and the light on a wall is resolved as finely as its elements without a
system as large as their number. The element-to-patch factor F_ej is the element's row of
form factors to every element, summed over each patch's elements: it does not depend on how
the receiving patch is cut, so rows computed at one subdivision stay valid at the next.

:func:`refine` is the adaptive loop: split where the light changes (the worst change
between neighbours, :func:`contrast`, or each element's share of the squared error,
:func:`local_error`), compute the new elements' rows only, solve again. :func:`mesh_error` measures a mesh against a finer one
(``prosim bench adaptive``).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse

from .errors import MeshError
from .patches.hierarchy import Hierarchy
from .records import FormFactors, Solution


@dataclass(frozen=True)
class Substructured:
    """What :func:`substructure` gives.

    Attributes
    ----------
    patches : Solution
        The coarse system's solution (on ``hierarchy.patches``).
    elements : Solution
        The elements' radiosities (on ``hierarchy.elements()``: render this one).
    element_factors : (m, n) float
        F_ej, from every element to every patch.
    patch_factors : FormFactors
        The patches' F_ij gathered from them (what the patches' system was solved with).
    element_back_factors : (m, n) float or None
        T_ej, where solid walls transmit (else None).
    """

    patches: Solution
    elements: Solution
    element_factors: np.ndarray
    patch_factors: FormFactors
    element_back_factors: np.ndarray | None = None


def element_factors(hierarchy: Hierarchy, method, rows=None,
                    exact_where_visible: bool = True, progress: bool = False) -> np.ndarray:
    """(m, n) F_ej from elements (``rows``: leaf positions, default all) to whole patches.

    Each element's row comes from ``method`` over all the elements, summed over each
    patch's. With ``exact_where_visible`` (Baum et al.'s hybrid, here between an element and
    a whole patch), where the patch is in plain view of the element's centre (shadow rays to
    its centre and inset corners all clear) and either emits or matters (F_ej > 1e-3 by
    the method or exactly), F_ej is Lambert's exact point-to-polygon factor instead; an
    emitting patch in front of the element takes it even when partly hidden, times the
    share of those five rays that are clear. The row's other entries are scaled to keep its
    sum. Without
    it, a hemicube's aliasing (a few per cent of F at resolution 32, a pattern that moves
    with each element's centre) would be most of what finer elements change: it is the
    noise the subdivision criterion would chase. ``progress``: a bar for each pass.
    """
    from tqdm import tqdm

    from .formfactors import get_method

    method = get_method(method)             # a name, or a method as it is
    elements = hierarchy.elements()
    out = _summed_over_patches(hierarchy, elements, method, rows, back=False,
                               progress=f"element factors ({method.name})" if progress else None)
    if exact_where_visible:
        rows = np.arange(elements.n) if rows is None else np.asarray(rows)
        blocks = np.array_split(np.arange(len(rows)), max(1, len(rows) // 64))
        for block in tqdm(blocks, desc="exact where in plain view", disable=not progress,
                          unit="block", leave=False):
            out[block] = _exact_where_visible(hierarchy.patches, elements, rows[block],
                                              out[block])
    return out


def element_back_factors(hierarchy: Hierarchy, method, rows=None) -> np.ndarray:
    """(m, n) T_ej from the backs of elements (``rows``, default all) to whole patches:
    what passes through a solid transmitting wall (Rushmeier & Torrance 1987); 0 for
    elements of other patches (a sheet's side takes its twin's F instead)."""
    from .formfactors import get_method

    method = get_method(method)             # a name, or a method as it is
    elements = hierarchy.elements()
    rows = np.arange(elements.n) if rows is None else np.asarray(rows)
    solid = _solid_transmitters(hierarchy.patches)[hierarchy.patch[hierarchy.leaves][rows]]
    out = np.zeros((len(rows), hierarchy.patches.n))
    if solid.any():
        out[solid] = _summed_over_patches(hierarchy, elements, method, rows[solid], back=True)
    return out


def _solid_transmitters(patches) -> np.ndarray:
    """(n,) bool: patches that transmit light and are not a sheet's side."""
    return (patches.transmittance.max(axis=1) > 0) & (patches.twin < 0)


def _summed_over_patches(hierarchy, elements, method, rows=None, back: bool = False,
                         progress: str | None = None) -> np.ndarray:
    """``method``'s rows (its back rows if ``back``) from elements ``rows`` over every
    element, summed over the elements of each patch: (len(rows), n). ``progress``: a bar
    with that title."""
    from scipy.sparse import csr_matrix
    from tqdm import tqdm

    rows = np.arange(elements.n) if rows is None else np.asarray(rows)
    n = hierarchy.patches.n
    patch = hierarchy.patch[hierarchy.leaves]
    if not method.sums_into_columns:
        into_patches = csr_matrix((np.ones(elements.n), (patch, np.arange(elements.n))),
                                  shape=(n, elements.n))                # (n, m): 1 where e in j
    out = np.zeros((len(rows), n))
    start = 0
    element_rows = method._back_rows if back else method._rows
    blocks = np.array_split(rows, max(1, len(rows) // 64))
    for block in tqdm(blocks, desc=progress, disable=progress is None, unit="block",
                      leave=False):
        if method.sums_into_columns:      # (b, m) rows would make this O(m^2)
            out[start:start + len(block)] = element_rows(elements, block, columns=patch)[0]
        else:
            to_elements = element_rows(elements, block)[0]                 # (b, m)
            out[start:start + len(block)] = (into_patches @ to_elements.T).T
        start += len(block)
    return out


def _facing(points, normals, polygons, centres, polygon_normals, slack: float = 0.0):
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


def _exact_where_visible(patches, elements, block, rows):
    """``rows`` (b, n) with the pairs that matter and are in plain view made exact."""
    from .formfactors.hybrid import visible_fraction
    from .formfactors.polygons import point_to_polygon

    b, n = rows.shape
    emits = patches.emission.max(axis=1) > 0
    # every emitter (a small one far off may fall between a hemicube's cells, or fill one)
    # and whatever matters, by the method or exactly. The exact factor is computed only
    # where it can be over 0 and could be chosen: a patch that faces away from the element's
    # centre, or lies wholly behind its plane, gives 0; one of area A whose nearest point is
    # d away gives at most A / (pi d^2), so where that is under 1e-3 it matters only as an
    # emitter or by the method (most of a large scene, from any one element)
    from .formfactors.base import cached_on

    centres, normal = elements.centroids[block], elements.normals[block]
    reach = cached_on(patches, "circumradii", _circumradii)
    d = np.maximum(np.linalg.norm(centres[:, None, :] - patches.centroids[None], axis=2)
                   - reach[None], 0.0)                                       # (b, n)
    with np.errstate(divide="ignore"):
        may_matter = patches.areas[None] > 1e-3 * np.pi * d ** 2
    tiny = 1e-12 * float(np.ptp(patches.vertices, axis=0).max())   # keep the borderline
    sends = _facing(centres[:, None], normal[:, None], patches.polygons()[None],
                    patches.centroids[None], patches.normals[None], slack=tiny)
    r, j = np.nonzero(sends & (emits[None] | (rows > 1e-3) | may_matter))
    x, normal = centres[r], normal[r]
    exact = point_to_polygon(x, normal, patches.polygons(j))
    chosen = (exact > 0) & (emits[j] | (exact > 1e-3) | (rows[r, j] > 1e-3))
    r, j, x, normal, exact = r[chosen], j[chosen], x[chosen], normal[chosen], exact[chosen]
    if not len(r):
        return rows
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


def substructure(hierarchy: Hierarchy, method="hemicube", solver="auto", tol: float = 1e-9,
                 factors: np.ndarray | None = None,
                 back_factors: np.ndarray | None = None,
                 progress: bool = False) -> Substructured:
    """Solve the patches with factors from the elements, then gather the elements.

    Parameters
    ----------
    hierarchy : Hierarchy
    method : str or form-factor method
    solver : str
        For the patches' system.
    factors, back_factors : (m, n) float, optional
        F_ej and T_ej already computed (see :func:`element_factors`,
        :func:`element_back_factors`; T only matters where solid walls transmit).
    progress : bool
        Bars while the element factors are computed.
    """
    from .formfactors import get_method
    from .solvers import solve

    method = get_method(method)             # a name, or a method as it is
    patches, elements = hierarchy.patches, hierarchy.elements()
    fe = element_factors(hierarchy, method, progress=progress) if factors is None else \
        np.asarray(factors)
    solid = _solid_transmitters(patches)
    te = None
    if solid.any():
        te = element_back_factors(hierarchy, method) if back_factors is None else \
            np.asarray(back_factors)
    patch = hierarchy.patch[hierarchy.leaves]
    areas = elements.areas
    # F_ij = sum over i's elements of A_e F_ej / A_i, as one sparse (n, m) product
    gather = sparse.csr_matrix((areas / patches.areas[patch], (patch, np.arange(len(patch)))),
                               shape=(patches.n, len(patch)))
    coarse = np.asarray(gather @ fe)
    back = None
    if (patches.twin >= 0).any() or te is not None:
        # a sheet's side sends on what reaches its twin; a solid wall what its back gathers
        back = coarse[np.maximum(patches.twin, 0)] * (patches.twin >= 0)[:, None]
        if te is not None:
            back[solid] = np.asarray(gather @ te)[solid]
    F = FormFactors(coarse, patches.areas, f"{method.name} (by elements)", method.parameters(),
                    back=back)
    solution = solve(patches, F, solver, tol=tol)
    arriving = fe @ solution.radiosity                                     # (m, 3)
    twin = elements.twin
    through = np.where((twin >= 0)[:, None], arriving[np.maximum(twin, 0)], 0.0)
    if te is not None:
        through = through + te @ solution.radiosity
    radiosity = elements.emission + elements.reflectance * arriving + \
        elements.transmittance * through
    fine = Solution(radiosity, areas, f"substructured ({solution.solver})",
                    solution.parameters, solution.steps, solution.converged, solution.seconds,
                    solution.history, patches=elements, irradiance=arriving)
    return Substructured(solution, fine, fe, F, te)


@dataclass(frozen=True)
class Refined:
    """What :func:`refine` gives: the final hierarchy and substructured solution, per round
    the element count and how many elements were split, and the criterion and threshold it
    ran to."""

    hierarchy: Hierarchy
    result: Substructured
    rounds: tuple
    threshold: float
    criterion: str = "max"


def _corner_sharing(elements) -> tuple[np.ndarray, np.ndarray]:
    """Each used corner's element and its (vertex, smoothing group) class: elements of one
    class share that corner within one smoothing group (see
    :func:`prosim.render.vertices.smoothing_groups`). Two (k,) int arrays."""
    from .render.vertices import smoothing_groups

    corners = elements.corners
    used = corners >= 0
    owner = np.broadcast_to(np.arange(elements.n)[:, None], corners.shape)[used]
    keys = np.stack([corners[used], smoothing_groups(elements)[owner]], axis=1)
    return owner, np.unique(keys, axis=0, return_inverse=True)[1].ravel()


def contrast(elements, radiosity: np.ndarray, white: float) -> np.ndarray:
    """(m,) float: for each element, the largest difference of luminance between the
    elements of its own smoothing group (its planar region, or the facets of one curved
    face; see :func:`prosim.render.vertices.smoothing_groups`) that share one of its
    corners, over ``white`` (the luminance shown near white): how much the light changes
    across it. An element with no such neighbour gets inf: nothing tells how the light
    changes across it, so it is split once to find out."""
    from .render.tonemap import LUMINANCE

    luminance = radiosity @ LUMINANCE
    owner, group = _corner_sharing(elements)
    high = np.full(group.max() + 1, -np.inf)
    low = np.full(group.max() + 1, np.inf)
    np.maximum.at(high, group, luminance[owner])
    np.minimum.at(low, group, luminance[owner])
    spread = np.zeros(elements.n)
    np.maximum.at(spread, owner, high[group] - low[group])
    sharing = np.bincount(group, minlength=group.max() + 1)[group]     # elements per corner
    alone = np.bincount(owner, weights=sharing > 1, minlength=elements.n) == 0
    return np.where(alone, np.inf, spread / white)


def emitter_factors(hierarchy: Hierarchy, rows=None, inset: float = 1e-2) -> np.ndarray:
    """(len(rows), 5, e) float32: form factors from sample points of elements (``rows``:
    leaf positions, default all) to the e emitting patches: at each element's centre
    (sample 0) and at its corners moved ``inset`` of the way towards it (samples 1-4; 0 for
    a triangle's fourth).

    Each is Lambert's exact point-to-polygon factor, if a shadow ray reaches the emitter's
    centre. The light straight from the emitters is what changes fastest (a lamp's falloff,
    a shadow's edge); these samples see it inside an element, where its neighbours'
    radiosities cannot (:func:`direct_light`, :func:`local_error`). Light that reaches a
    point only through a transmitting surface is not counted."""
    from .formfactors.polygons import point_to_polygon
    from .formfactors.visibility import Visibility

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
        keep = _facing(points[p], normals[p], polygons[e], centres[e], facing_way[e])
        p, e = p[keep], e[keep]
        factor = point_to_polygon(points[p], normals[p], polygons[e])
        seen = factor > 0
        p, e, factor = p[seen], e[seen], factor[seen]
        clear = visibility.unblocked(points[p] + visibility.offset * normals[p], aim[e])
        out[p[clear], e[clear]] = factor[clear]
    out = out.reshape(len(rows), 5, len(emitters))
    out[:, 1:][elements.corners[rows] < 0] = 0.0
    return out


def direct_light(hierarchy: Hierarchy, factors: np.ndarray,
                 patch_radiosity: np.ndarray) -> np.ndarray:
    """(m, 5) float: the luminance each element's samples reflect straight from the
    emitting patches at their radiosity ``patch_radiosity`` ((n, 3), the patches' solution;
    ``factors`` from :func:`emitter_factors`, on every leaf). With the emitters' radiosity,
    not only their emission, a furnace (every wall emits) shows the uniform light it has."""
    from .render.tonemap import LUMINANCE

    patches = hierarchy.patches
    emitters = np.flatnonzero(patches.emission.max(axis=1) > 0)
    arriving = factors @ np.asarray(patch_radiosity)[emitters]             # (m, 5, 3)
    reflectance = patches.reflectance[hierarchy.patch[hierarchy.leaves]]
    return (arriving * reflectance[:, None, :]) @ LUMINANCE


def local_error(elements, radiosity: np.ndarray, white: float,
                direct: np.ndarray | None = None) -> np.ndarray:
    """(m,) float: how much the shown luminance (clipped at ``white``) varies over each
    element, as the mean square of its difference from the element's own value,
    (1/A_e) integral over e of (L(x) - L_e)^2 dA, over white^2: what a flat element's
    area adds to a picture's squared error.

    The larger of two estimates:

    * the element's gradient, by least squares from the luminance of the neighbours of its
      smoothing group that share a corner (as :func:`contrast` finds them), spread over
      the element: a linear field g.x varies over a polygon with mean square
      sum_k (g.(p_k - c))^2 / 12 over its corners p_k (exact for triangles and
      parallelograms);
    * the direct light at its corners (``direct``, (m, 5) from :func:`direct_light`),
      which sees a shadow edge or a lamp's falloff inside the element.

    An element with no neighbour in its group gets inf, as in :func:`contrast`: nothing
    tells how the light changes across it, so it is split once to find out."""
    from .render.tonemap import LUMINANCE

    own = radiosity @ LUMINANCE
    luminance = np.minimum(own, white)
    gradient, alone = _gradients(elements, luminance)
    corners = elements.polygons() - elements.centroids[:, None]             # (m, 4, 3)
    used = elements.corners >= 0
    linear = np.where(used, np.einsum("mkx,mx->mk", corners, gradient), 0.0)
    estimate = (linear ** 2).sum(axis=1) / 12
    if direct is not None:
        sampled = np.where(used, _shown_at_corners(own, white, direct) - luminance[:, None],
                           0.0)
        estimate = np.maximum(estimate, (sampled ** 2).sum(axis=1) / 12)
    return np.where(alone, np.inf, estimate / white ** 2)


def _shown_at_corners(own, white, direct):
    """(m, 4): the luminance shown at each element's corner samples: its own, changed by
    the direct light there against its centre's, clipped at white."""
    return np.minimum(own[:, None] + direct[:, 1:] - direct[:, :1], white)


def _gradients(elements, luminance):
    """(m, 3) float: each element's luminance gradient in its plane, by least squares from
    the neighbours of its smoothing group that share a corner; and (m,) bool: the elements
    with no such neighbour (their gradient is 0: nothing tells)."""
    from scipy import sparse as sp

    owner, group = _corner_sharing(elements)
    incidence = sp.csr_matrix((np.ones(len(owner)), (owner, group)),
                              shape=(elements.n, group.max() + 1))
    pairs = sp.triu(incidence @ incidence.T, k=1).tocoo()
    a = np.concatenate([pairs.row, pairs.col])
    b = np.concatenate([pairs.col, pairs.row])
    normal = elements.normals
    offset = elements.centroids[b] - elements.centroids[a]
    offset -= np.einsum("ij,ij->i", offset, normal[a])[:, None] * normal[a]
    moments = np.zeros((elements.n, 3, 3))
    np.add.at(moments, a, offset[:, :, None] * offset[:, None, :])
    rhs = np.zeros((elements.n, 3))
    np.add.at(rhs, a, offset * (luminance[b] - luminance[a])[:, None])
    # no information along the normal (nor along a lone neighbour's line): a small ridge,
    # in proportion to each element's spread of neighbours, keeps the systems regular
    ridge = 1e-9 + 1e-6 * np.einsum("mii->m", moments)
    system = moments + (ridge + 1.0)[:, None, None] * normal[:, :, None] * normal[:, None, :] + \
        ridge[:, None, None] * np.eye(3)
    gradient = np.linalg.solve(system, rhs[:, :, None])[:, :, 0]
    return gradient, np.bincount(a, minlength=elements.n) == 0


HALVING_RATIO = 2.0     # halve where the light changes this many times more along one axis


def split_axes(tree: Hierarchy, radiosity: np.ndarray, white: float,
               direct: np.ndarray | None = None, min_edge: float = 0.0,
               ratio: float = HALVING_RATIO, aspect: float = 8.0,
               elements=None) -> np.ndarray:
    """(m,) int: how to split each element (leaf) of ``tree``, as
    :meth:`Hierarchy.subdivide` takes it: -1 into four, 0 or 1 halved across that axis.

    A quad is halved across the axis along which the shown luminance (clipped at
    ``white``) changes more than ``ratio`` times as much as along the other: by its
    gradient (as :func:`local_error` estimates it), or by the direct light at its corners
    (``direct``, (m, 5) from :func:`direct_light`) where that changes more. Halving then
    removes most of the change for one element more, where four children would take
    three. A quad is also halved when only one of its axes is longer than ``min_edge``,
    and never into children more than ``aspect`` times as long as wide. ``elements``:
    ``tree.elements()``, where the caller has it already."""
    from .render.tonemap import LUMINANCE

    leaves = tree.leaves
    lengths = tree.axis_lengths()[leaves]
    long = lengths > min_edge * (1 + 1e-9)
    out = np.full(len(leaves), -1)
    if np.isfinite(ratio):                 # ratio = inf: min_edge's rule alone
        own = np.asarray(radiosity) @ LUMINANCE
        elements = tree.elements() if elements is None else elements
        gradient, _ = _gradients(elements, np.minimum(own, white))
        change = np.abs(np.einsum("mkx,mx->mk", tree.axis_vectors(leaves), gradient))
        if direct is not None:
            a, b, c, d = _shown_at_corners(own, white, direct).T
            change = np.maximum(change, np.abs(np.stack([b - a + c - d, c - b + d - a],
                                                        axis=1)) / 2)
        slim = lengths / 2 * aspect >= lengths[:, ::-1]       # halving keeps the aspect
        for axis in (0, 1):
            out[(change[:, axis] > ratio * change[:, 1 - axis]) & long[:, axis] &
                slim[:, axis]] = axis
    for axis in (0, 1):
        out[long[:, axis] & ~long[:, 1 - axis]] = axis
    out[tree.corners[leaves, 3] < 0] = -1
    return out


CRITERIA = ("max", "rms")
DEFAULT_THRESHOLDS = {"max": 0.1, "rms": 1e-3}


def refine(patches, method="hemicube", threshold: float | None = None, max_depth: int = 3,
           budget: int | None = None, solver: str = "auto", progress: bool = False,
           min_edge: float = 0.0, start: Hierarchy | None = None,
           criterion: str = "max", anisotropic: bool = True) -> Refined:
    """The adaptive loop: solve, split the elements where the light changes more than
    ``threshold``, compute the new elements' factors only, solve again; until nothing is
    split, ``max_depth`` levels of four-way splits (a halving counts a half,
    :meth:`Hierarchy.depths`), or ``budget`` elements (the largest changes first).
    Elements no longer than ``min_edge`` along either axis (:meth:`Hierarchy.axis_lengths`)
    stay whole, and no axis is halved once it is that short: a uniform mesh of that size
    (:meth:`Hierarchy.until`) is finer everywhere.

    ``criterion`` says what "changes" means, and so which error the mesh keeps down (the
    default ``threshold`` is :data:`DEFAULT_THRESHOLDS` of it):

    * ``"max"``: the largest difference of luminance between neighbouring elements, over
      the luminance shown near white (:func:`contrast`): no element differs from its
      neighbours by more than ``threshold`` (e.g. 0.1) -- the worst error;
    * ``"rms"``: the element's share of a flat picture's mean-square error over the
      surfaces that do not emit, sqrt(A_e local_error_e / A) (:func:`local_error`, with
      the direct light sampled at the corners of each new element, see
      :func:`emitter_factors`): no element adds more than ``threshold`` squared (e.g.
      1e-3) to the squared RMS error over white -- the error on the whole. It splits a big
      element of gentle change before a small one of sharp change, as the RMS weighs them.
      The samples' factors take 20 bytes per element and emitting patch.

    ``start``: the hierarchy of ``patches`` to begin from (default: each patch one element),
    such as ``Hierarchy.of(patches).until(0.5)``: a uniform floor of resolution, where the
    light changes gently everywhere (``prosim bench adaptive`` shows what it buys).

    ``anisotropic``: a quad across which the light changes along one direction (a shadow's
    straight edge, a wall's falloff from a lamp) is halved across it rather than split in
    four (:func:`split_axes`); otherwise every split makes four."""
    from .formfactors import get_method
    from .render.tonemap import KEY, auto_exposure

    if criterion not in CRITERIA:
        raise MeshError(f"refine: criterion is {criterion!r}; give one of {CRITERIA}")
    if threshold is None:
        threshold = DEFAULT_THRESHOLDS[criterion]
    if not threshold > 0:
        raise MeshError(f"refine: threshold is {threshold}; give a positive fraction of "
                        f"white, e.g. {DEFAULT_THRESHOLDS[criterion]:g}")
    method = get_method(method)             # a name, or a method as it is
    tree = Hierarchy.of(patches) if start is None else start
    if tree.patches is not patches:
        raise MeshError("refine: start must be a hierarchy of the same patches "
                        "(Hierarchy.of(patches)...)")
    factors = element_factors(tree, method)
    back = element_back_factors(tree, method) if _solid_transmitters(patches).any() else None
    to_emitters = emitter_factors(tree) if criterion == "rms" else None
    rounds = []
    while True:
        result = substructure(tree, method, solver, factors=factors, back_factors=back)
        elements = result.elements.patches
        white = KEY / auto_exposure(elements, result.elements.radiosity)
        leaves = tree.leaves
        direct = None
        if criterion == "max":
            change = contrast(elements, result.elements.radiosity, white)
        else:
            dark = elements.emission.max(axis=1) == 0
            area = elements.areas[dark].sum() if dark.any() else elements.areas.sum()
            direct = direct_light(tree, to_emitters, result.patches.radiosity)
            change = np.sqrt(elements.areas * local_error(
                elements, result.elements.radiosity, white, direct) / area)
        # a quad halved across one axis only where its other is already min_edge or shorter
        # (so a uniform mesh of min_edge is finer everywhere), and, if anisotropic, where
        # the light changes along one direction
        axes = split_axes(tree, result.elements.radiosity, white, direct, min_edge,
                          ratio=HALVING_RATIO if anisotropic else np.inf, elements=elements)
        deeper = tree.depths()[leaves] + np.where(axes < 0, 1.0, 0.5)
        candidates = np.flatnonzero((change > threshold) & (deeper <= max_depth + 1e-9)
                                    & (tree.axis_lengths()[leaves].max(axis=1) >
                                       min_edge * (1 + 1e-9)))
        if budget is not None:      # the largest changes first; a split adds 3 elements or 1
            candidates = candidates[np.argsort(-change[candidates], kind="stable")]
            added = np.cumsum(np.where(axes[candidates] < 0, 3, 1))
            candidates = candidates[added <= max(0, budget - len(leaves))]
        split = leaves[candidates]
        rounds.append((len(leaves), len(split)))
        if progress:
            print(f"refine: {len(leaves)} elements, {len(split)} to split", flush=True)
        if not len(split):
            return Refined(tree, result, tuple(rounds), threshold, criterion)
        finer = tree.subdivide(split, axes[candidates])
        factors = _extend(factors, tree, finer, lambda rows: element_factors(finer, method, rows))
        if back is not None:
            back = _extend(back, tree, finer,
                           lambda rows: element_back_factors(finer, method, rows))
        if to_emitters is not None:
            to_emitters = _extend(to_emitters, tree, finer,
                                  lambda rows: emitter_factors(finer, rows))
        tree = finer


def _extend(rows: np.ndarray, tree: Hierarchy, finer: Hierarchy, compute) -> np.ndarray:
    """(m', ...): the rows of ``tree``'s leaves that ``finer`` keeps, and
    ``compute(positions)`` for its new leaves only."""
    kept = np.isin(finer.leaves, tree.leaves)
    out = np.zeros((len(finer.leaves), *rows.shape[1:]), rows.dtype)
    out[kept] = rows[np.searchsorted(tree.leaves, finer.leaves[kept])]
    out[~kept] = compute(np.flatnonzero(~kept))
    return out


def mesh_error(tree: Hierarchy, radiosity: np.ndarray, reference: Hierarchy,
               reference_radiosity: np.ndarray, shading: str = "flat",
               clip: float | None = None) -> tuple[float, float]:
    """RMS and max error of the elements' radiosity against a finer ``reference`` (a
    hierarchy of the same patches split wherever ``tree`` is), at the reference's element
    centres.

    ``shading="flat"``: each element's radiosity held constant over it (the patch
    radiosity); ``"gouraud"``: interpolated from its vertices, as the picture shows it.
    Errors are luminance differences (both luminances first clipped at ``clip`` if given:
    a picture's white, above which it shows no difference) over the reference's area-mean
    luminance of the surfaces that do not emit; RMS is area-weighted over the reference's
    elements.

    Parameters
    ----------
    radiosity : (m, 3) float
        On ``tree.leaves``.
    reference_radiosity : (m', 3) float
        On ``reference.leaves``.
    """
    from .render.tonemap import LUMINANCE
    from .render.vertices import shaded_values

    owner = tree.locate(reference)
    fine = reference.elements()
    if shading == "flat":
        values = np.asarray(radiosity)[owner]
    elif shading == "gouraud":
        values = shaded_values(tree.elements(), radiosity, owner, fine.centroids)
    else:
        raise ValueError(f"mesh_error: shading is {shading!r}; give 'flat' or 'gouraud'")
    clip = np.inf if clip is None else clip
    difference = np.minimum(values @ LUMINANCE, clip) - \
        np.minimum(reference_radiosity @ LUMINANCE, clip)
    dark = fine.emission.max(axis=1) == 0
    scale = (fine.areas[dark] @ (reference_radiosity[dark] @ LUMINANCE)) / fine.areas[dark].sum()
    rms = np.sqrt(fine.areas @ difference ** 2 / fine.areas.sum())
    return float(rms / scale), float(np.abs(difference).max() / scale)
