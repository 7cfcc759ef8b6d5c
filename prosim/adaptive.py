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

This is the first part of the adaptive loop (issue 6): the subdivision criterion, the loop
and its benchmark come next.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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
    """

    patches: Solution
    elements: Solution
    element_factors: np.ndarray


def element_factors(hierarchy: Hierarchy, method, rows=None) -> np.ndarray:
    """(m, n) F_ej from elements (``rows``: leaf positions, default all) to whole patches."""
    from .formfactors import get_method

    method = get_method(method) if isinstance(method, str) else method
    elements = hierarchy.elements()
    rows = np.arange(elements.n) if rows is None else np.asarray(rows)
    patch = hierarchy.patch[hierarchy.leaves]
    out = np.zeros((len(rows), hierarchy.patches.n))
    start = 0
    for block in np.array_split(rows, max(1, len(rows) // 64)):
        to_elements = method._rows(elements, block)[0]                 # (b, m)
        # sum each row over the elements of every patch
        for j in range(len(block)):
            out[start + j] = np.bincount(patch, weights=to_elements[j],
                                         minlength=hierarchy.patches.n)
        start += len(block)
    return out


def substructure(hierarchy: Hierarchy, method="hemicube", solver="auto", tol: float = 1e-9,
                 factors: np.ndarray | None = None) -> Substructured:
    """Solve the patches with factors from the elements, then gather the elements.

    Parameters
    ----------
    hierarchy : Hierarchy
    method : str or form-factor method
    solver : str
        For the patches' system.
    factors : (m, n) float, optional
        F_ej already computed (see :func:`element_factors`).
    """
    from .solvers import solve

    patches, elements = hierarchy.patches, hierarchy.elements()
    if (patches.transmittance.max(axis=1)[patches.twin < 0] > 0).any():
        raise NotImplementedError("substructuring handles transmission through sheets "
                                  "(prosim.scene.Sheet); solid transmitting walls need back "
                                  "factors per element, not done yet")
    fe = element_factors(hierarchy, method) if factors is None else np.asarray(factors)
    patch = hierarchy.patch[hierarchy.leaves]
    areas = elements.areas
    coarse = np.zeros((patches.n, patches.n))
    np.add.at(coarse, patch, areas[:, None] * fe)
    coarse /= patches.areas[:, None]
    back = coarse[np.maximum(patches.twin, 0)] * (patches.twin >= 0)[:, None] \
        if (patches.twin >= 0).any() else None
    F = FormFactors(coarse, patches.areas, f"{getattr(method, 'name', method)} (by elements)",
                    back=back)
    solution = solve(patches, F, solver, tol=tol)
    arriving = fe @ solution.radiosity                                     # (m, 3)
    twin = elements.twin
    through = np.where((twin >= 0)[:, None], arriving[np.maximum(twin, 0)], 0.0)
    radiosity = elements.emission + elements.reflectance * arriving + \
        elements.transmittance * through
    fine = Solution(radiosity, areas, f"substructured ({solution.solver})",
                    solution.parameters, solution.steps, solution.converged, solution.seconds,
                    solution.history, patches=elements, irradiance=arriving)
    return Substructured(solution, fine, fe)


@dataclass(frozen=True)
class Refined:
    """What :func:`refine` gives: the final hierarchy and substructured solution, and per
    round the element count and how many elements were split."""

    hierarchy: Hierarchy
    result: Substructured
    rounds: tuple


def contrast(elements, radiosity: np.ndarray, white: float) -> np.ndarray:
    """(m,) float: for each element, the largest difference of luminance between the
    elements of its own region that share one of its corners, over ``white`` (the luminance
    shown near white): how much the light changes across it."""
    from .render.tonemap import LUMINANCE

    luminance = radiosity @ LUMINANCE
    corners = elements.corners
    used = corners >= 0
    owner = np.broadcast_to(np.arange(elements.n)[:, None], corners.shape)[used]
    keys = np.stack([corners[used], elements.region[owner]], axis=1)
    _, group = np.unique(keys, axis=0, return_inverse=True)
    group = group.ravel()
    high = np.full(group.max() + 1, -np.inf)
    low = np.full(group.max() + 1, np.inf)
    np.maximum.at(high, group, luminance[owner])
    np.minimum.at(low, group, luminance[owner])
    spread = np.zeros(elements.n)
    np.maximum.at(spread, owner, high[group] - low[group])
    return spread / white


def refine(patches, method="hemicube", threshold: float = 0.05, max_depth: int = 3,
           budget: int | None = None, solver: str = "auto", progress: bool = False) -> Refined:
    """The adaptive loop: solve, split the elements across which the light changes by more
    than ``threshold`` (of near-white luminance, see :func:`contrast`), compute the new
    elements' factors only, solve again; until nothing is split, ``max_depth`` levels, or
    ``budget`` elements."""
    from .formfactors import get_method
    from .render.tonemap import KEY, auto_exposure

    if not threshold > 0:
        raise ValueError(f"threshold is {threshold}; give a positive fraction, e.g. 0.05")
    method = get_method(method) if isinstance(method, str) else method
    tree = Hierarchy.of(patches)
    factors = element_factors(tree, method)
    rounds = []
    while True:
        result = substructure(tree, method, solver, factors=factors)
        elements = result.elements.patches
        white = KEY / auto_exposure(elements, result.elements.radiosity)
        leaves = tree.leaves
        split = leaves[(contrast(elements, result.elements.radiosity, white) > threshold)
                       & (tree.level[leaves] < max_depth)]
        if budget is not None:
            split = split[:max(0, (budget - len(leaves)) // 3)]
        rounds.append((len(leaves), len(split)))
        if progress:
            print(f"refine: {len(leaves)} elements, {len(split)} to split", flush=True)
        if not len(split):
            return Refined(tree, result, tuple(rounds))
        finer = tree.subdivide(split)
        new_leaves = finer.leaves
        kept = np.isin(new_leaves, leaves)
        rows = np.zeros((len(new_leaves), patches.n))
        rows[kept] = factors[np.searchsorted(leaves, new_leaves[kept])]
        rows[~kept] = element_factors(finer, method, rows=np.flatnonzero(~kept))
        tree, factors = finer, rows
