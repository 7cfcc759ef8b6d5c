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

:func:`refine` is the adaptive loop: split where the light changes, compute the new
elements' rows only, solve again. :func:`mesh_error` measures a mesh against a finer one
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
                    exact_where_visible: bool = True) -> np.ndarray:
    """(m, n) F_ej from elements (``rows``: leaf positions, default all) to whole patches.

    Each element's row comes from ``method`` over all the elements, summed over each
    patch's. With ``exact_where_visible`` (Baum et al.'s hybrid, here between an element and
    a whole patch), where the patch is in plain view of the element's centre (shadow rays to
    its centre and inset corners all clear) and either emits or matters (F_ej > 1e-3 by
    the method or exactly), F_ej is Lambert's exact point-to-polygon factor instead, and the
    row's other entries are scaled to keep its sum. Without
    it, a hemicube's aliasing (a few per cent of F at resolution 32, a pattern that moves
    with each element's centre) would be most of what finer elements change: it is the
    noise the subdivision criterion would chase.
    """
    from .formfactors import get_method

    method = get_method(method)             # a name, or a method as it is
    elements = hierarchy.elements()
    out = _summed_over_patches(hierarchy, elements, method._rows, rows)
    if exact_where_visible:
        rows = np.arange(elements.n) if rows is None else np.asarray(rows)
        for block in np.array_split(np.arange(len(rows)), max(1, len(rows) // 64)):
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
        out[solid] = _summed_over_patches(hierarchy, elements, method._back_rows, rows[solid])
    return out


def _solid_transmitters(patches) -> np.ndarray:
    """(n,) bool: patches that transmit light and are not a sheet's side."""
    return (patches.transmittance.max(axis=1) > 0) & (patches.twin < 0)


def _summed_over_patches(hierarchy, elements, element_rows, rows=None) -> np.ndarray:
    """``element_rows(elements, block)``'s (b, m) rows over every element, summed over the
    elements of each patch: (len(rows), n)."""
    rows = np.arange(elements.n) if rows is None else np.asarray(rows)
    patch = hierarchy.patch[hierarchy.leaves]
    out = np.zeros((len(rows), hierarchy.patches.n))
    start = 0
    for block in np.array_split(rows, max(1, len(rows) // 64)):
        to_elements = element_rows(elements, block)[0]                 # (b, m)
        for j in range(len(block)):
            out[start + j] = np.bincount(patch, weights=to_elements[j],
                                         minlength=hierarchy.patches.n)
        start += len(block)
    return out


def _exact_where_visible(patches, elements, block, rows):
    """``rows`` (b, n) with the pairs that matter and are in plain view made exact."""
    from .formfactors.hybrid import wholly_visible
    from .formfactors.polygons import point_to_polygon

    b, n = rows.shape
    r, j = np.repeat(np.arange(b), n), np.tile(np.arange(n), b)
    x, normal = elements.centroids[block][r], elements.normals[block][r]
    exact = point_to_polygon(x, normal, patches.polygons(j))
    # every emitter (a small one far off may fall between a hemicube's cells, or fill one)
    # and whatever matters, by the method or exactly
    emits = patches.emission.max(axis=1) > 0
    chosen = (exact > 0) & (emits[j] | (exact > 1e-3) | (rows[r, j] > 1e-3))
    r, j, x, normal, exact = r[chosen], j[chosen], x[chosen], normal[chosen], exact[chosen]
    if not len(r):
        return rows
    clear = wholly_visible(patches, x, normal, j, 1, 1.0)[:, 0]
    r, j, exact = r[clear], j[clear], exact[clear]
    # the cells a method gave a small lamp too many (or too few) belong to what lies around
    # it: the rest of the row takes them up in proportion, so the row keeps its sum (1 in a
    # closed scene) and no light is lost or made
    made = np.zeros_like(rows)
    made[r, j] = exact
    kept = np.where(made > 0, 0.0, rows)
    left = kept.sum(axis=1)
    scale = np.divide(np.maximum(rows.sum(axis=1) - made.sum(axis=1), 0.0), left,
                      out=np.ones_like(left), where=left > 0)
    return made + kept * scale[:, None]


def substructure(hierarchy: Hierarchy, method="hemicube", solver="auto", tol: float = 1e-9,
                 factors: np.ndarray | None = None,
                 back_factors: np.ndarray | None = None) -> Substructured:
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
    """
    from .formfactors import get_method
    from .solvers import solve

    method = get_method(method)             # a name, or a method as it is
    patches, elements = hierarchy.patches, hierarchy.elements()
    fe = element_factors(hierarchy, method) if factors is None else np.asarray(factors)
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
    the element count and how many elements were split, and the threshold it ran to."""

    hierarchy: Hierarchy
    result: Substructured
    rounds: tuple
    threshold: float


def contrast(elements, radiosity: np.ndarray, white: float) -> np.ndarray:
    """(m,) float: for each element, the largest difference of luminance between the
    elements of its own smoothing group (its planar region, or the facets of one curved
    face; see :func:`prosim.render.vertices.smoothing_groups`) that share one of its
    corners, over ``white`` (the luminance shown near white): how much the light changes
    across it. An element with no such neighbour gets inf: nothing tells how the light
    changes across it, so it is split once to find out."""
    from .render.tonemap import LUMINANCE
    from .render.vertices import smoothing_groups

    luminance = radiosity @ LUMINANCE
    corners = elements.corners
    used = corners >= 0
    owner = np.broadcast_to(np.arange(elements.n)[:, None], corners.shape)[used]
    keys = np.stack([corners[used], smoothing_groups(elements)[owner]], axis=1)
    _, group = np.unique(keys, axis=0, return_inverse=True)
    group = group.ravel()
    high = np.full(group.max() + 1, -np.inf)
    low = np.full(group.max() + 1, np.inf)
    np.maximum.at(high, group, luminance[owner])
    np.minimum.at(low, group, luminance[owner])
    spread = np.zeros(elements.n)
    np.maximum.at(spread, owner, high[group] - low[group])
    sharing = np.bincount(group, minlength=group.max() + 1)[group]     # elements per corner
    alone = np.bincount(owner, weights=sharing > 1, minlength=elements.n) == 0
    return np.where(alone, np.inf, spread / white)


def refine(patches, method="hemicube", threshold: float = 0.1, max_depth: int = 3,
           budget: int | None = None, solver: str = "auto", progress: bool = False,
           min_edge: float = 0.0, start: Hierarchy | None = None) -> Refined:
    """The adaptive loop: solve, split the elements across which the light changes by more
    than ``threshold`` (of near-white luminance, see :func:`contrast`), compute the new
    elements' factors only, solve again; until nothing is split, ``max_depth`` levels, or
    ``budget`` elements. Elements whose longest edge is ``min_edge`` or less stay whole.

    ``start``: the hierarchy of ``patches`` to begin from (default: each patch one element),
    such as ``Hierarchy.of(patches).until(0.5)``: a uniform floor of resolution, where the
    light changes gently everywhere (``prosim bench adaptive`` shows what it buys)."""
    from .formfactors import get_method
    from .render.tonemap import KEY, auto_exposure

    if not threshold > 0:
        raise MeshError(f"refine: threshold is {threshold}; give a positive fraction of "
                        "white, e.g. 0.1")
    method = get_method(method)             # a name, or a method as it is
    tree = Hierarchy.of(patches) if start is None else start
    if tree.patches is not patches:
        raise MeshError("refine: start must be a hierarchy of the same patches "
                        "(Hierarchy.of(patches)...)")
    factors = element_factors(tree, method)
    back = element_back_factors(tree, method) if _solid_transmitters(patches).any() else None
    rounds = []
    while True:
        result = substructure(tree, method, solver, factors=factors, back_factors=back)
        elements = result.elements.patches
        white = KEY / auto_exposure(elements, result.elements.radiosity)
        leaves = tree.leaves
        change = contrast(elements, result.elements.radiosity, white)
        candidates = np.flatnonzero((change > threshold) & (tree.level[leaves] < max_depth)
                                    & (tree.longest_edges()[leaves] > min_edge * (1 + 1e-9)))
        if budget is not None:      # the largest changes first; a split adds 3 elements
            candidates = candidates[np.argsort(-change[candidates], kind="stable")]
            candidates = candidates[:max(0, (budget - len(leaves)) // 3)]
        split = leaves[candidates]
        rounds.append((len(leaves), len(split)))
        if progress:
            print(f"refine: {len(leaves)} elements, {len(split)} to split", flush=True)
        if not len(split):
            return Refined(tree, result, tuple(rounds), threshold)
        finer = tree.subdivide(split)
        factors = _extend(factors, tree, finer, lambda rows: element_factors(finer, method, rows))
        if back is not None:
            back = _extend(back, tree, finer,
                           lambda rows: element_back_factors(finer, method, rows))
        tree = finer


def _extend(rows: np.ndarray, tree: Hierarchy, finer: Hierarchy, compute) -> np.ndarray:
    """(m', n): the rows of ``tree``'s leaves that ``finer`` keeps, and ``compute(positions)``
    for its new leaves only."""
    kept = np.isin(finer.leaves, tree.leaves)
    out = np.zeros((len(finer.leaves), rows.shape[1]))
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
