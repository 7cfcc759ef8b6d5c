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
