"""``progressive``: progressive refinement (Cohen, Chen, Wallace & Greenberg 1988).

Shooting instead of gathering: each step takes the patch i with the most unshot power
(A_i dB_i) and sends its unshot radiosity dB_i out: every patch j receives
rho_j F_ji dB_i, plus tau_j T_ji dB_i through transmitting patches, and dB_i is set to 0.
What it needs of F is the column F_*i, and where the form factors come from decides how it
gets it:

- **a stored matrix**: it reads the column F_*i (and T_*i). It then solves
  B = E + rho F B + tau T B, the system of every other solver, whatever F is: with the
  hemicube's factors, which are not reciprocal, it converges to what ``direct`` gives.
  The shots of a step run in one compiled jax loop on a device copy of F^T (its columns
  contiguous), or in numpy reading the columns of the stored matrix (``device=False``).
- **rows on demand** (no matrix, a form-factor ``method``): Cohen's shooter hemicube. It
  asks the method for the shooter's own row F_i* and takes the column by reciprocity,
  F_ji = (A_i / A_j) F_ij; the transmission column T_*i comes from the back rows of the
  transmitting patches. No matrix is stored: memory stays O(n) (a 20 000-patch scene is
  fine). Where the method's factors are reciprocal (``analytic``, ``nishita``, ``raycast``)
  that is the same system. Where they are not (the hemicube's), it is another one, with
  F'_ji = A_i F_ij / A_j in place of F_ji: it converges to ``direct`` on those factors,
  not on the hemicube's matrix (lesson 7 measures how far apart they are).

Intermediate images (``Solution.states``) add the ambient term (Cohen 1988): the unshot
power spread uniformly, reflected by the average reflectance.

Parameters
----------
shots_per_step : int, default 1
    Shots between recorded steps (states, history).
cached_rows : int, default 256
    Rows on demand: form-factor rows kept for patches that shoot again (memory:
    cached_rows x n floats); 0 recomputes every row. A stored matrix needs none.
ambient : bool, default True
    Whether the radiosities shown (``state["display"]``, kept as ``Solution.states``)
    include the ambient term; the solution's ``radiosity`` never does.
device : bool, default True
    With a stored matrix, shoot in a compiled jax loop on a device copy of F^T (built
    from a numpy transpose: two copies at the peak); False reads the columns of the stored
    matrix in numpy, with no copy (when memory is short; a strided read, slower per shot).

The ``residual`` it records is the unshot radiosity, sum |dB| / sum E. After every shot
B = E + K (B - dB) exactly (K = rho F + tau T, of the system it shoots), so the residual
of B in that system is K dB.
"""
from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..bounds import FLAG, Knob
from .base import Solver, SolverError
from .kernels import device_arrays, kernel


@kernel()
def shoot(device, b, unshot, count):
    """``count`` shots, each by the patch with the most unshot power: patch j receives
    rho_j F_ji dB_i and tau_j T_ji dB_i, the column i of F and T (row i of F^T and T^T).
    ``b``, ``unshot`` : (n, 3); returns them after the shots."""
    import jax
    import jax.numpy as jnp

    rho, tau, a = device["reflectance"], device["transmittance"], device["areas"]

    def body(_, carry):
        b, unshot = carry
        i = jnp.argmax(a * unshot.sum(axis=1))
        shot = unshot[i]
        gain = rho * device["factors_transposed"][i][:, None] * shot
        if "back_transposed" in device:
            gain = gain + tau * device["back_transposed"][i][:, None] * shot
        return b + gain, (unshot + gain).at[i].set(0.0)
    return jax.lax.fori_loop(0, count, body, (b, unshot))


@dataclass(frozen=True)
class ProgressiveRefinement(Solver):
    shots_per_step: int = 1
    ambient: bool = True
    cached_rows: int = 256
    device: bool = True

    name: ClassVar[str] = "progressive"
    kind: ClassVar[str] = "shooting"
    needs_matrix: ClassVar[bool] = False
    estimate_is_bound: ClassVar[bool] = True
    knobs: ClassVar[dict[str, Knob]] = {
        "shots_per_step": Knob(1, 10 ** 6, integer=True, why="shots between two records"),
        "ambient": FLAG, "device": FLAG,
        "cached_rows": Knob(0, 1 << 16, integer=True, why="rows kept from the method; each is "
                            "8 n bytes")}

    def matrix_copies(self, problem):
        # F^T on the device, built from a numpy transpose (as Southwell's)
        return 2 if problem.matrix is not None and self.device else 0

    def init(self, problem):
        b = problem.emission.copy()
        state = {"radiosity": b, "residual": b.copy(), "shots": 0}
        if problem.matrix is not None and self.device:   # the shots of a step: one compiled loop
            state["device"] = device_arrays(problem, ("factors_transposed", "back_transposed"))
            return self._with_display(problem, state)
        transmitting = np.flatnonzero(problem.transmittance.max(axis=1) > 0)
        if len(transmitting) and problem.back is None:
            if problem.method is None:
                raise SolverError("transmitting patches need back factors or a method")
            back = np.stack([problem.method.back_row(problem.patches, i) for i in transmitting])
        else:
            back = None if problem.back is None else problem.back[transmitting]
        state["transmitting"], state["back_rows"] = transmitting, back
        state["cache"] = OrderedDict()
        state["irradiance"] = np.zeros_like(b)     # what the shots delivered: F B, gathered
        return self._with_display(problem, state)

    def _column(self, problem, state, i):
        """(n,) F_ji for every j: the stored matrix's column i, or, with rows on demand,
        the shooter's row by reciprocity, (A_i / A_j) F_ij."""
        if problem.matrix is not None:
            return problem.matrix[:, i]
        return problem.areas[i] / problem.areas * self._row(problem, state, i)

    def _row(self, problem, state, i):
        cache = state["cache"]
        if i in cache:
            cache.move_to_end(i)
            return cache[i]
        row = problem.method.row(problem.patches, i)
        if self.cached_rows:
            cache[i] = row
            if len(cache) > self.cached_rows:
                cache.popitem(last=False)
        return row

    def step(self, problem, state):
        if "device" in state:
            b, unshot = shoot(state["device"], state["radiosity"], state["residual"],
                              self.shots_per_step)
            new = {**state, "radiosity": np.asarray(b), "residual": np.asarray(unshot),
                   "shots": state["shots"] + self.shots_per_step}
            return self._with_display(problem, new)
        # one column at a time (the stored matrix's, or from rows on demand), in numpy
        b, unshot = state["radiosity"].copy(), state["residual"].copy()
        irradiance = state["irradiance"].copy()
        areas, rho, tau = problem.areas, problem.reflectance, problem.transmittance
        for _ in range(self.shots_per_step):
            i = int(np.argmax(areas * unshot.sum(axis=1)))
            shot = unshot[i].copy()
            if not shot.any():
                break
            received = self._column(problem, state, i)[:, None] * shot[None, :]   # F_ji dB_i
            gain = rho * received
            if len(state["transmitting"]):
                t = state["transmitting"]
                # T_ji for the transmitting j: from their stored back rows, column i
                gain[t] += tau[t] * state["back_rows"][:, i][:, None] * shot[None, :]
            b += gain
            unshot += gain
            unshot[i] = 0.0
            irradiance += received
        new = {**state, "radiosity": b, "residual": unshot, "irradiance": irradiance,
               "shots": state["shots"] + self.shots_per_step}
        return self._with_display(problem, new)

    def shown(self, state):
        return state["display"]

    def _with_display(self, problem, state):
        if not self.ambient:
            return {**state, "display": state["radiosity"]}
        a = problem.areas
        rho_avg = (a[:, None] * problem.reflectance).sum(axis=0) / a.sum()
        ambient = (a[:, None] * state["residual"]).sum(axis=0) / a.sum() / (1 - rho_avg)
        return {**state, "display": state["radiosity"] + problem.reflectance * ambient}

    def steps_needed(self, problem, tol):
        # each round of n shots leaves about ``worst`` of the unshot light. With rows on
        # demand, a shot sends A_i dB_i sum_j F_ij <= A_i dB_i: max(rho + tau) of it stays.
        # A stored matrix's columns need not be reciprocal (a shot may send more power than
        # it takes away); a round of shots is then about a Southwell sweep, by the spectral
        # bound of K = rho F + tau T (max rho + tau again where rows sum to 1 and F is
        # reciprocal)
        if problem.matrix is None:
            worst = float((problem.reflectance + problem.transmittance).max())
        else:
            worst = problem.spectral_bound()
        if worst <= 0:
            return 1.0
        if worst >= 1:     # no convergence to estimate (the solve refuses such factors)
            return math.inf
        return problem.n * math.log(tol) / math.log(worst) / self.shots_per_step

    def unshot(self, problem, state):
        return float((problem.areas[:, None] * state["residual"]).sum())
