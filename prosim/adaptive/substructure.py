"""Substructuring (Cohen, Greenberg, Immel & Brock 1986): patches shoot, elements receive.

The patches' system is solved with factors gathered from the elements',

    F_ij = sum over elements e of patch i of (A_e / A_i) F_ej,

and each element then takes its radiosity from the patches' in one gather,

    B_e = E_e + rho_e sum_j F_ej B_j    (+ tau_e sum_j F_twin(e) j B_j on a sheet),

so a patch's radiosity is exactly the area-weighted mean of its elements' (the hierarchy's
consistency), and the light on a wall is resolved as finely as its elements without a
system as large as their number. The element-to-patch factors F_ej are
:func:`prosim.formfactors.elements.element_factors`.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse

from ..formfactors import get_method
from ..formfactors.elements import element_back_factors, element_factors, solid_transmitters
from ..patches.hierarchy import Hierarchy
from ..records import FormFactors, Solution
from ..solvers import solve


@dataclass(frozen=True)
class Substructured:
    """What :func:`substructure` gives.

    Attributes
    ----------
    patch_solution : Solution
        The coarse system's solution (on ``hierarchy.patches``).
    element_solution : Solution
        The elements' radiosities (on ``hierarchy.elements()``: render this one).
    element_factors : (m, n) float
        F_ej, from every element to every patch.
    patch_factors : FormFactors
        The patches' F_ij gathered from them (what the patches' system was solved with).
    element_back_factors : (m, n) float or None
        T_ej, where solid walls transmit (else None).
    """

    patch_solution: Solution
    element_solution: Solution
    element_factors: np.ndarray
    patch_factors: FormFactors
    element_back_factors: np.ndarray | None = None


def substructure(hierarchy: Hierarchy, method="hemicube", solver="auto", tol: float = 1e-9,
                 factors: np.ndarray | None = None,
                 back_factors: np.ndarray | None = None,
                 progress: bool = False, exact_order: int = 0) -> Substructured:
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
    exact_order : int
        The exact factors where in plain view at the elements' centres (0) or as area means
        over a Gauss rule of this order (see :func:`prosim.formfactors.elements.
        element_factors`).
    """
    method = get_method(method)
    patches, elements = hierarchy.patches, hierarchy.elements()
    factors = element_factors(hierarchy, method, progress=progress, exact_order=exact_order) \
        if factors is None else np.asarray(factors)
    solid = solid_transmitters(patches)
    if solid.any():
        back_factors = element_back_factors(hierarchy, method) if back_factors is None else \
            np.asarray(back_factors)
    else:
        back_factors = None
    patch = hierarchy.patch[hierarchy.leaves]
    areas = elements.areas
    # F_ij = sum over i's elements of A_e F_ej / A_i, as one sparse (n, m) product
    gather = sparse.csr_matrix((areas / patches.areas[patch], (patch, np.arange(len(patch)))),
                               shape=(patches.n, len(patch)))
    coarse = np.asarray(gather @ factors)
    back = None
    if (patches.twin >= 0).any() or back_factors is not None:
        # a sheet's side sends on what reaches its twin; a solid wall what its back gathers
        back = coarse[np.maximum(patches.twin, 0)] * (patches.twin >= 0)[:, None]
        if back_factors is not None:
            back[solid] = np.asarray(gather @ back_factors)[solid]
    F = FormFactors(coarse, patches.areas, f"{method.name} (by elements)", method.parameters(),
                    back=back)
    solution = solve(patches, F, solver, tol=tol)
    arriving = factors @ solution.radiosity                                # (m, 3)
    twin = elements.twin
    through = np.where((twin >= 0)[:, None], arriving[np.maximum(twin, 0)], 0.0)
    if back_factors is not None:
        through = through + back_factors @ solution.radiosity
    radiosity = elements.emission + elements.reflectance * arriving + \
        elements.transmittance * through
    fine = Solution(radiosity, areas, f"substructured ({solution.solver})",
                    solution.parameters, solution.steps, solution.converged, solution.seconds,
                    solution.history, patches=elements, irradiance=arriving)
    return Substructured(solution, fine, factors, F, back_factors)
