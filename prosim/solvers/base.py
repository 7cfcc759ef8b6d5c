"""The contract every radiosity solver follows, and the loop that runs them.

The system, per colour band (equation (4) of the original paper, with transmission):

    B = E + diag(rho) F B + diag(tau) T B,    i.e.   (I - K) B = E,  K = rho F + tau T.

A solver has ``init(problem) -> state``, ``step(state) -> state``, ``done(state, tol)``
and a ``kind`` (direct, gathering, shooting). :func:`run` loops, records the residual and
the unshot energy after every step, and stops at ``max_steps`` -- saying how many steps
convergence would need rather than stopping silently.
"""
from __future__ import annotations

import dataclasses
import functools
import math
import time
from typing import ClassVar

import numpy as np

from ..bounds import Knob, check_knobs
from ..errors import SolverError
from ..formfactors.base import FormFactorMethod, cached_on
from ..records import FormFactors, Patches, Solution

# the tolerances ``prosim compare`` sweeps an iterative solver over
COMPARE_TOLERANCES = (1e-2, 1e-3, 1e-4, 1e-6, 1e-8)


@dataclasses.dataclass(frozen=True)
class Problem:
    """The radiosity system of a set of patches.

    Attributes
    ----------
    patches : Patches
    emission, reflectance, transmittance : (n, 3) float
    areas : (n,) float
    matrix : (n, n) float or None
        F, when stored (progressive refinement can do without it).
    back : (n, n) float or None
        T, the transmission factors (rows of non-transmitting patches are zero).
    method : FormFactorMethod or None
        Gives rows on demand when ``matrix`` is None.
    """

    patches: Patches
    emission: np.ndarray
    reflectance: np.ndarray
    transmittance: np.ndarray
    areas: np.ndarray
    matrix: np.ndarray | None
    back: np.ndarray | None
    method: FormFactorMethod | None = None

    @property
    def n(self) -> int:
        return len(self.areas)

    def operator(self, band: int) -> np.ndarray:
        """(n, n) K = diag(rho) F + diag(tau) T of one colour band (a new array)."""
        if self.matrix is None:
            raise SolverError("this solver needs the stored form-factor matrix; compute it with "
                              "prosim.form_factors(patches, method), or use solver='progressive'")
        k = self.reflectance[:, band, None] * self.matrix
        if self.back is not None:
            k += self.transmittance[:, band, None] * self.back
        return k

    def residual(self, radiosity: np.ndarray) -> np.ndarray:
        """(n, 3) E + K B - B, without forming K."""
        out = self.emission + self.reflectance * (self.matrix @ radiosity) - radiosity
        if self.back is not None:
            out = out + self.transmittance * (self.back @ radiosity)
        return out

    def spectral_bound(self) -> float:
        """The spectral radius of K, or an upper bound on it: the largest row sum, and where
        that reaches 1 (loose factors, transmission) the Perron root by power iteration.
        Computed once per problem (an O(n^2) pass or more; choose, steps_needed and run
        each ask for it)."""
        return self._spectral_bound

    @functools.cached_property      # the record is frozen; cached_property writes __dict__
    def _spectral_bound(self) -> float:
        rows = self.reflectance * self.matrix.sum(axis=1)[:, None]
        if self.back is not None:
            rows = rows + self.transmittance * self.back.sum(axis=1)[:, None]
        bound = float(rows.max())
        if bound < 1:
            return bound
        # K >= 0: the power iteration from a positive vector converges to the Perron root
        x = np.ones_like(self.emission)
        estimate = bound
        for _ in range(60):
            y = self.reflectance * (self.matrix @ x)
            if self.back is not None:
                y = y + self.transmittance * (self.back @ x)
            estimate = float((y.sum(axis=0) / x.sum(axis=0)).max())
            x = y / np.maximum(y.max(axis=0), 1e-300)
        return estimate


# rows may sum above 1 by a sampling method's noise (measured at the lowest settings compare
# sweeps: hybrid and nishita to 1.034, raycast at 4 samples to 1.065, at 1 sample to 1.19, on
# room, cornell_box, cube_in_cube and hollow_pyramid); above this, light is being made
# (analytic, blind to occlusion, sums to 1.26 .. 2.16 on them)
MAX_ROW_SUM = 1.25
# what :func:`run` takes beside the solver's own knobs
RUN_KNOBS = {"tol": Knob(1e-14, 1, why="the relative residual to reach; double precision "
                         "rounds below 1e-14"),
             "max_steps": Knob(1, 10 ** 9, integer=True)}
CHECK_ROWS = 1024           # rows checked at a time (no n x n temporaries)


def check_factors(matrix: np.ndarray, what: str = "F") -> None:
    """A SolverError unless the (n, n) factors are finite, >= 0, and each row sums to at
    most MAX_ROW_SUM (light leaving a patch cannot arrive more than whole); the
    message names the first entry or row at fault and by how much."""
    worst, worst_row, over = 0.0, -1, 0
    for start in range(0, len(matrix), CHECK_ROWS):
        block = matrix[start:start + CHECK_ROWS]
        bad = ~np.isfinite(block)
        if bad.any() or block.min() < 0:
            i, j = np.argwhere(bad | (np.where(bad, 0.0, block) < 0))[0]
            raise SolverError(f"form factors: {what}[{start + i}, {j}] is "
                              f"{block[i, j].item()!r}; form factors are finite and >= 0 "
                              "(recompute them, or check what built them)")
        sums = block.sum(axis=1)
        over += int((sums > MAX_ROW_SUM).sum())
        if sums.max() > worst:
            worst, worst_row = float(sums.max()), start + int(sums.argmax())
    if over:
        raise SolverError(f"form factors: row {worst_row} of {what} sums to {worst:.4g} ({over} "
                          f"rows above {MAX_ROW_SUM}): more light arrives than "
                          "leaves, as when a method that ignores occlusion (analytic) meets an "
                          "occluded scene; use a method that sees occlusion, or check=False "
                          "to solve them anyway")


def _check_values(form_factors: FormFactors) -> bool:
    check_factors(np.asarray(form_factors.matrix))
    if form_factors.back is not None:
        check_factors(np.asarray(form_factors.back), "T")
    return True


def make_problem(patches: Patches, form_factors: FormFactors | None, method=None,
                 check: bool = True) -> Problem:
    """Check and assemble the system; every ill-posed case is an error before any work.
    ``check``: also the form factors' values (:func:`check_factors`), an O(n^2) pass."""
    if not isinstance(patches, Patches):
        raise SolverError(f"solve needs prosim Patches, got {type(patches).__name__}")
    n = patches.n
    rho, tau, emission = patches.reflectance, patches.transmittance, patches.emission
    for name, value in (("reflectance", rho), ("transmittance", tau), ("emission", emission)):
        if not np.all(np.isfinite(value)) or value.min() < 0:
            raise SolverError(f"patch {name} must be finite and >= 0")
    worst = int(np.argmax((rho + tau).max(axis=1)))
    if (rho + tau).max() >= 1:
        material = patches.materials[patches.material[worst]].name
        raise SolverError(f"patch {worst} (material {material!r}) has reflectance + "
                          f"transmittance {float((rho + tau)[worst].max())} >= 1: the system is "
                          "singular (no energy is ever absorbed); make it < 1")
    matrix = back = None
    if form_factors is not None:
        if not isinstance(form_factors, FormFactors):
            raise SolverError(f"form_factors must be prosim FormFactors, got "
                              f"{type(form_factors).__name__}")
        if form_factors.n != n:
            raise SolverError(f"the form factors are for {form_factors.n} patches, the patches "
                              f"are {n}; compute them for these patches")
        matrix = np.asarray(form_factors.matrix)
        back = None if form_factors.back is None else np.asarray(form_factors.back)
        if tau.max() > 0 and back is None:
            raise SolverError("some patches transmit light but the form factors have no back "
                              "(transmission) factors; compute them with back=True or 'auto'")
        if check:      # once per (immutable) FormFactors: solving it again costs nothing more
            cached_on(form_factors, "values checked", _check_values)
    elif method is None:
        raise SolverError("give the form factors (prosim.form_factors(...)) or, for "
                          "progressive refinement, a form-factor method to ask rows of")
    if emission.max() <= 0:
        raise SolverError("nothing emits light: every patch has zero emission")
    return Problem(patches, emission, rho, tau, patches.areas, matrix, back, method)


@dataclasses.dataclass(frozen=True)
class Solver:
    """Base class: a frozen dataclass of knobs with ``init`` and ``step`` (:func:`run` loops
    them and decides when to stop).

    Class attributes: ``name`` (the registry key), ``kind`` (direct, gathering or
    shooting), ``needs_matrix`` (False: works from rows on demand),
    ``compare_tolerances``, the tolerances ``prosim compare`` solves at ((None,): one
    exact solve), and ``estimate_is_bound``: :meth:`steps_needed` is an upper bound, often
    far above what the solve takes, so it is printed and a ``max_steps`` below it is no
    reason to refuse (otherwise the estimate is close, and such a ``max_steps`` is refused
    before any work). ``knobs``: knob -> :class:`~prosim.bounds.Knob`, what each knob may
    be, checked when the solver is made (every knob declares one).
    """

    name: ClassVar[str] = ""
    kind: ClassVar[str] = "gathering"
    needs_matrix: ClassVar[bool] = True
    compare_tolerances: ClassVar[tuple] = COMPARE_TOLERANCES
    estimate_is_bound: ClassVar[bool] = False
    knobs: ClassVar[dict[str, Knob]] = {}

    def __post_init__(self):
        check_knobs(self.name, self.parameters(), self.knobs, SolverError)

    def init(self, problem: Problem) -> dict:
        raise NotImplementedError

    def step(self, problem: Problem, state: dict) -> dict:
        raise NotImplementedError

    def radiosity(self, state: dict) -> np.ndarray:
        return state["radiosity"]

    def shown(self, state: dict) -> np.ndarray:
        """What a picture of this state shows (kept as ``Solution.states``): the radiosity,
        unless the solver adds a display term (progressive refinement's ambient)."""
        return self.radiosity(state)

    def unshot(self, problem: Problem, state: dict) -> float:
        """Power not yet distributed: sum_i A_i |r_i| over bands (shooters keep it exactly)."""
        return float((problem.areas[:, None] * np.abs(state["residual"])).sum())

    def parameters(self) -> dict:
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    def steps_needed(self, problem: Problem, tol: float) -> float:
        """About how many steps reaching ``tol`` takes (1 when it does not depend on rho)."""
        return 1.0

    def matrix_copies(self, problem: Problem) -> int:
        """How many n x n arrays (each of F and T) the solve allocates beside the problem's own,
        at its peak: one device copy for the jax kernels."""
        return 0 if problem.matrix is None else 1


def run(solver: Solver, problem: Problem, tol: float, max_steps: int, progress: bool = False,
        keep_states: bool = False) -> Solution:
    """Loop init/step until the relative residual is below ``tol`` or ``max_steps``.

    The relative residual is max over bands of sum_i |E + K B - B|_i / sum_i E_i."""
    check_knobs(f"solve ({solver.name})", {"tol": tol, "max_steps": max_steps}, RUN_KNOBS,
                SolverError)
    needed = solver.steps_needed(problem, tol)
    if problem.matrix is not None and solver.kind != "direct":
        radius = problem.spectral_bound()
        if radius >= 1:
            raise SolverError(f"the system does not converge: the spectral radius of rho F + tau T "
                              f"is about {radius:.4f} >= 1 (form factors whose rows sum above 1, "
                              "e.g. an unoccluded method in an occluded scene); use factors that "
                              "see occlusion, or solver='direct'")
    if needed > max_steps and not solver.estimate_is_bound:
        bound = problem.spectral_bound() if problem.matrix is not None else \
            float((problem.reflectance + problem.transmittance).max())
        raise SolverError(f"{solver.name} would need about {needed:.3g} steps to reach "
                          f"tol={tol} (each step shrinks the error by about {bound:.4f}, the "
                          f"spectral bound of rho F + tau T) but max_steps is {max_steps}; "
                          "raise max_steps (prosim run --max-steps), or use solver='direct'")
    # the residual of each band relative to its emitted radiosity; the worst band counts
    per_band = np.abs(problem.emission).sum(axis=0)
    scale = np.where(per_band > 1e-12 * per_band.max(), per_band, per_band.max())
    start = time.perf_counter()
    state = solver.init(problem)
    history = {"residual": [], "unshot": [], "seconds": []}
    states = []

    def record():
        history["residual"].append(float((np.abs(state["residual"]).sum(axis=0) / scale).max()))
        history["unshot"].append(solver.unshot(problem, state))
        history["seconds"].append(time.perf_counter() - start)
        if keep_states:
            states.append(solver.shown(state).copy())

    record()
    steps = 0
    from tqdm import tqdm
    if progress and solver.estimate_is_bound:
        print(f"{solver.name}: at most about {needed:.3g} steps to tol={tol} (a bound; it "
              f"stops when converged, or at max_steps={max_steps})", flush=True)
    # the bar counts to the steps the solver expects, not to max_steps
    with tqdm(total=max(1, min(max_steps, math.ceil(needed))), desc=f"solve ({solver.name})",
              disable=not progress, unit="step") as bar:
        while history["residual"][-1] > tol and steps < max_steps:
            state = solver.step(problem, state)
            steps += 1
            record()
            bar.update(1)
            bar.set_postfix(residual=f"{history['residual'][-1]:.2e}")
    converged = history["residual"][-1] <= tol
    radiosity = solver.radiosity(state)
    if not np.all(np.isfinite(radiosity)):
        raise SolverError(f"{solver.name} produced non-finite radiosities; report this")
    # what arrives at each patch's front, H = F B (for pictures and energy checks)
    irradiance = problem.matrix @ radiosity if problem.matrix is not None else \
        state.get("irradiance")
    return Solution(radiosity=radiosity, areas=problem.areas, solver=solver.name,
                    parameters=solver.parameters(), steps=steps, converged=converged,
                    seconds=time.perf_counter() - start,
                    history={k: np.array(v) for k, v in history.items()},
                    states=tuple(states), patches=problem.patches, irradiance=irradiance)
