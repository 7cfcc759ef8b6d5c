"""(Patches, FormFactors) -> Solution, by interchangeable solvers (one file each).

``solve(patches, form_factors, solver, tol, max_steps)``; ``SOLVERS`` maps names to classes.
"""
from __future__ import annotations

from ..records import FormFactors, Patches, Solution
from ..registry import instantiate
from .base import Problem, Solver, SolverError, make_problem, run
from .cg import ConjugateGradient
from .direct import Direct
from .gauss_seidel import GaussSeidel
from .jacobi import Jacobi
from .progressive import ProgressiveRefinement
from .southwell import Southwell

SOLVERS: dict[str, type[Solver]] = {cls.name: cls for cls in (
    Jacobi, GaussSeidel, Southwell, ProgressiveRefinement, Direct, ConjugateGradient)}
DIRECT_LIMIT = 4000          # patches: above this, LU's n^3 loses to iterating


def get_solver(solver: str | Solver = "gauss_seidel", **knobs) -> Solver:
    if isinstance(solver, Solver):
        return solver
    return instantiate(SOLVERS, solver, knobs, "solver", SolverError, also=" or 'auto'")


def solve(patches: Patches, form_factors: FormFactors | None = None, solver="gauss_seidel",
          tol: float = 1e-6, max_steps: int = 10_000, method=None, progress: bool = False,
          keep_states: bool = False, **knobs) -> Solution:
    """Radiosities of ``patches`` (all three bands at once).

    Parameters
    ----------
    form_factors : FormFactors, optional
        The matrix (and back factors where patches transmit). Progressive refinement can
        work without it, asking ``method`` (a form-factor method) for rows.
    solver : str
        A name in ``SOLVERS``, or "auto": direct up to DIRECT_LIMIT patches with a matrix,
        Gauss-Seidel above, progressive refinement without a matrix.
    tol : float
        Relative residual to reach: max over bands of sum |E + K B - B| / sum E.
    keep_states : bool
        Keep every step's radiosities (for animations).
    """
    if isinstance(method, str):
        from ..formfactors import get_method
        method = get_method(method)
    problem = make_problem(patches, form_factors, method)
    if solver == "auto":
        solver = "progressive" if problem.matrix is None else \
            "direct" if problem.n <= DIRECT_LIMIT else "gauss_seidel"
    chosen = get_solver(solver, **knobs)
    if chosen.needs_matrix and problem.matrix is None:
        raise SolverError(f"solver {chosen.name!r} needs the form-factor matrix; pass "
                          "form_factors=prosim.form_factors(patches, ...), or use 'progressive'")
    return run(chosen, problem, tol, max_steps, progress, keep_states)


__all__ = ["solve", "get_solver", "SOLVERS", "Solver", "SolverError", "Problem", "Solution"]
