"""(Patches, FormFactors) -> Solution, by interchangeable solvers (one file each).

``solve(patches, form_factors, solver, tol, max_steps)``; ``SOLVERS`` maps names to classes.
"""
from __future__ import annotations

import dataclasses

from ..formfactors import get_method
from ..memory import check_room
from ..records import FormFactors, Patches, Solution
from ..registry import instantiate
from ..bounds import check_knobs
from .base import RUN_KNOBS, Problem, Solver, SolverError, make_problem, run
from .cg import ConjugateGradient
from .direct import Direct
from .gauss_seidel import GaussSeidel
from .jacobi import Jacobi
from .progressive import ProgressiveRefinement
from .southwell import Southwell

SOLVERS: dict[str, type[Solver]] = {cls.name: cls for cls in (
    Jacobi, GaussSeidel, Southwell, ProgressiveRefinement, Direct, ConjugateGradient)}
EXACT_SOLVE_TOL = 1e-10      # what exact_solution's conjugate gradients reach: nothing visible
DIRECT_LIMIT = 2000          # patches: LU is exact and under a second here; above, n^3 loses
SLOW_BOUND = 0.95            # spectral bound above which Jacobi's steps (ln tol / ln bound)
                             # lose to conjugate gradients' (about the square root of that)


def get_solver(solver: str | Solver = "gauss_seidel", **knobs) -> Solver:
    if isinstance(solver, Solver):
        return solver
    return instantiate(SOLVERS, solver, knobs, "solver", SolverError, also=" or 'auto'")


def solve(patches: Patches, form_factors: FormFactors | None = None, solver="gauss_seidel",
          tol: float = 1e-6, max_steps: int = 10_000, method=None, progress: bool = False,
          keep_states: bool = False, check: bool = True, **knobs) -> Solution:
    """Radiosities of ``patches`` (all three bands at once).

    Parameters
    ----------
    form_factors : FormFactors, optional
        The matrix (and back factors where patches transmit). Progressive refinement can
        work without it, asking ``method`` (a form-factor method) for rows.
    solver : str
        A name in ``SOLVERS``, or "auto" (see :func:`choose`; the reason is recorded in the
        solution's ``parameters["auto"]``).
    tol : float
        Relative residual to reach: max over bands of sum |E + K B - B| / sum E.
    keep_states : bool
        Keep every step's radiosities (for animations).
    check : bool
        Check the form factors first: finite, >= 0, rows summing to at most MAX_ROW_SUM, 1.25
        (:func:`prosim.solvers.base.check_factors`); False skips the O(n^2) pass, and solves
        factors that break it (an unoccluded method in an occluded scene, on purpose).
    """
    check_knobs("solve", {"tol": tol, "max_steps": max_steps}, RUN_KNOBS, SolverError)
    if isinstance(method, str):
        method = get_method(method)
    problem = make_problem(patches, form_factors, method, check)
    why = None
    if solver == "auto":
        solver, auto_knobs, why = choose(problem)
        knobs = {**auto_knobs, **knobs}
    chosen = get_solver(solver, **knobs)
    if chosen.needs_matrix and problem.matrix is None:
        raise SolverError(f"solver {chosen.name!r} needs the form-factor matrix; pass "
                          "form_factors=prosim.form_factors(patches, ...), or use 'progressive'")
    copies = chosen.matrix_copies(problem)
    if copies:
        n, plural = problem.n, "copy" if copies == 1 else "copies"
        check_room(copies * 8 * n ** 2 * (1 if problem.back is None else 2),
                   f"solver {chosen.name!r} ({copies} {plural} of the {n} x {n} matrix)",
                   "Use solver='auto' (it plans by memory), or 'progressive' with "
                   "device=False (shoots from the stored rows, no copy), or mesh coarser.")
    solution = run(chosen, problem, tol, max_steps, progress, keep_states)
    if why is None:
        return solution
    return dataclasses.replace(solution, parameters={**solution.parameters, "auto": why})


def exact_solution(patches: Patches, form_factors: FormFactors) -> Solution:
    """The solution of the factors' system to rounding, as references are made: LU up to
    DIRECT_LIMIT patches; above, where LU's n^3 would dominate, conjugate gradients to a
    relative residual of EXACT_SOLVE_TOL. The factors are not checked: comparisons solve
    what an unoccluded method gives an occluded scene, to show what that costs."""
    if patches.n <= DIRECT_LIMIT:
        return solve(patches, form_factors, "direct", check=False)
    return solve(patches, form_factors, "cg", tol=EXACT_SOLVE_TOL, max_steps=100_000,
                 check=False)


def choose(problem: Problem, free_bytes: int | None = None) -> tuple[str, dict, str]:
    """What ``solver="auto"`` runs on ``problem``: (solver name, knobs, the reason).

    By memory first, then size, then how slowly the system converges (measured on
    ``prosim bench solvers``: one Jacobi step is one matrix product at BLAS speed, which beats
    a Gauss-Seidel sweep's n sequential rows, so Jacobi wins for all but slow systems):

    - no stored matrix: ``progressive``, asking the form-factor method for rows;
    - up to DIRECT_LIMIT patches, if LU's n x n copy fits: ``direct`` (exact);
    - if a device copy of F (and T) fits: ``jacobi``, or ``cg`` when the spectral bound of
      K is above SLOW_BOUND;
    - otherwise ``progressive`` reading the stored rows in numpy (no copy at all).

    ``free_bytes``: the memory to plan with (default: what the machine has available now).
    """
    if problem.matrix is None:
        return "progressive", {}, "no stored matrix: shooting asks the method for rows"
    if free_bytes is None:
        import psutil
        free_bytes = psutil.virtual_memory().available
    n = problem.n
    copy = 8 * n * n * (1 if problem.back is None else 2)
    need = f"{copy / 2 ** 20:.0f} MiB for a copy of the matrix, {free_bytes / 2 ** 20:.0f} MiB free"
    if n <= DIRECT_LIMIT and 8 * n * n < 0.8 * free_bytes:
        return "direct", {}, f"{n} patches <= {DIRECT_LIMIT}: LU, exact ({need})"
    if copy < 0.8 * free_bytes:
        bound = problem.spectral_bound()
        if bound > SLOW_BOUND:
            return "cg", {}, f"slow convergence (spectral bound {bound:.4f} > {SLOW_BOUND}) ({need})"
        return "jacobi", {}, f"{n} patches, spectral bound {bound:.3f} ({need})"
    return "progressive", {"device": False}, f"memory is short ({need}): shooting from the " \
        "stored rows, no copy"


__all__ = ["solve", "exact_solution", "choose", "get_solver", "make_problem", "SOLVERS", "Solver", "SolverError",
           "Problem", "Solution"]
