"""The adaptive loop (:func:`refine`): solve, split the elements where the light changes,
compute the new elements' factors only, solve again.

Every round substructures (:mod:`prosim.adaptive.substructure`); a criterion
(:mod:`prosim.adaptive.criteria`) says which elements to split and how; rows of element
factors stay valid from one round to the next (they are to whole patches), so only the new
elements' rows are computed.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import MeshError
from ..formfactors import get_method
from ..formfactors.elements import (element_back_factors, element_factors, emitter_factors,
                                    solid_transmitters)
from ..patches.hierarchy import Hierarchy
from ..photometry import KEY, auto_exposure
from .criteria import (CRITERIA, DEFAULT_THRESHOLDS, HALVING_RATIO, contrast, direct_light,
                       local_error, split_axes)
from .substructure import Substructured, substructure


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
    if criterion not in CRITERIA:
        raise MeshError(f"refine: criterion is {criterion!r}; give one of {CRITERIA}")
    if threshold is None:
        threshold = DEFAULT_THRESHOLDS[criterion]
    if not threshold > 0:
        raise MeshError(f"refine: threshold is {threshold}; give a positive fraction of "
                        f"white, e.g. {DEFAULT_THRESHOLDS[criterion]:g}")
    method = get_method(method)
    tree = Hierarchy.of(patches) if start is None else start
    if tree.patches is not patches:
        raise MeshError("refine: start must be a hierarchy of the same patches "
                        "(Hierarchy.of(patches)...)")
    factors = element_factors(tree, method)
    back = element_back_factors(tree, method) if solid_transmitters(patches).any() else None
    to_emitters = emitter_factors(tree) if criterion == "rms" else None
    rounds = []
    while True:
        result = substructure(tree, method, solver, factors=factors, back_factors=back)
        shown = result.element_solution
        elements = shown.patches
        white = KEY / auto_exposure(elements, shown.radiosity)
        leaves = tree.leaves
        direct = None
        if criterion == "max":
            change = contrast(elements, shown.radiosity, white)
        else:
            dark = elements.emission.max(axis=1) == 0
            area = elements.areas[dark].sum() if dark.any() else elements.areas.sum()
            direct = direct_light(tree, to_emitters, result.patch_solution.radiosity)
            change = np.sqrt(elements.areas * local_error(
                elements, shown.radiosity, white, direct) / area)
        # a quad halved across one axis only where its other is already min_edge or shorter
        # (so a uniform mesh of min_edge is finer everywhere), and, if anisotropic, where
        # the light changes along one direction
        axes = split_axes(tree, shown.radiosity, white, direct, min_edge,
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
