"""``cg``: conjugate gradients on the symmetrised system.

With reciprocity (A_i F_ij = A_j F_ji) and no transmission, multiplying (I - rho F) B = E by
diag(A / rho) gives (diag(A / rho) - A F) B = (A / rho) E, whose matrix is symmetric and,
as rho < 1, strictly diagonally dominant: positive definite. CG, preconditioned by that
matrix's diagonal A / rho, converges as on I - rho F itself, whose condition number is at
most (1 + rho_max) / (1 - rho_max): in about sqrt of it steps per digit, whatever the
patches' areas. Patches with rho = 0 are solved outright (B = E) and removed first.

Where the factors are not reciprocal (a hemicube's, or any with transmission) the system is
not symmetric: ``cg`` says so and BiCGSTAB (``nonsymmetric="bicgstab"``) is used instead,
or ``nonsymmetric="symmetrise"`` averages A F with its transpose first (a repair, recorded).
All three bands iterate together, as the columns of (n, 3) arrays, in compiled jax steps.

Parameters
----------
nonsymmetric : {"bicgstab", "symmetrise", "error"}, default "bicgstab"
reciprocity_tolerance : float, default 1e-9
    Largest relative asymmetry of A F still treated as symmetric.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .base import Solver, SolverError
from .kernels import call, device_arrays, residual

CHOICES = ("bicgstab", "symmetrise", "error")


@dataclass(frozen=True)
class ConjugateGradient(Solver):
    nonsymmetric: str = "bicgstab"
    reciprocity_tolerance: float = 1e-9

    name: ClassVar[str] = "cg"
    kind: ClassVar[str] = "gathering"

    def __post_init__(self):
        if self.nonsymmetric not in CHOICES:
            raise SolverError(f"cg: nonsymmetric is {self.nonsymmetric!r}; one of "
                              f"{', '.join(CHOICES)}")

    def init(self, problem):
        asymmetry = _asymmetry(problem.matrix, problem.areas)
        transmits = problem.back is not None and problem.transmittance.max() > 0
        symmetric = asymmetry <= self.reciprocity_tolerance and not transmits
        if not symmetric and self.nonsymmetric == "error":
            raise SolverError(f"cg needs reciprocal form factors without transmission; these have "
                              f"asymmetry {asymmetry:.2e}{' and transmission' if transmits else ''}: "
                              "use nonsymmetric='bicgstab' or 'symmetrise'")
        mode = "cg" if symmetric else ("cg" if self.nonsymmetric == "symmetrise" and not transmits
                                       else "bicgstab")
        device = device_arrays(problem)
        symmetrise = {"symmetrise": self.nonsymmetric == "symmetrise"} if mode == "cg" else {}
        b = problem.emission.copy()
        return {"radiosity": b, "residual": residual(problem, b), "mode": mode,
                "asymmetry": asymmetry, "device": device, "symmetrise": symmetrise,
                "krylov": call(f"{mode}_start", device, **symmetrise)}

    def step(self, problem, state):
        """One iteration of the Krylov method, every band at once (compiled with jax)."""
        krylov, b, r = call(state["mode"], state["device"], state["krylov"], **state["symmetrise"])
        return {**state, "radiosity": np.asarray(b), "residual": np.asarray(r), "krylov": krylov}

    def steps_needed(self, problem, tol):
        return 1.0  # Krylov methods: a few dozen steps at most for these well-conditioned systems


def _asymmetry(matrix, areas, block=1024):
    """max |A_i F_ij - A_j F_ji| / max A_i F_ij, in blocks of rows (no n^2 temporaries)."""
    worst = largest = 0.0
    for start in range(0, len(areas), block):
        rows = slice(start, start + block)
        mine = areas[rows, None] * matrix[rows]
        theirs = (areas[:, None] * matrix[:, rows]).T
        worst = max(worst, float(np.abs(mine - theirs).max()))
        largest = max(largest, float(mine.max()))
    return worst / max(largest, 1e-300)
