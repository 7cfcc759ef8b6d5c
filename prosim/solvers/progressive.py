"""``progressive``: progressive refinement (Cohen, Chen, Wallace & Greenberg 1988).

Shooting instead of gathering: each step takes the patch with the most unshot power
(A_i dB_i), asks the form-factor method for that one row F_i*, and sends the power out:
every patch j receives rho_j F_ji dB_i = rho_j (A_i / A_j) F_ij dB_i (reciprocity), plus
tau_j T_ji dB_i through transmitting patches. No matrix is stored: memory stays O(n) with a
method that gives rows (a 20 000-patch scene is fine). With a stored matrix the shots of a
step run in one compiled jax loop; rows on demand are shot in numpy as they come.
Intermediate images (``Solution.states``) add the ambient term (Cohen 1988): the unshot
power spread uniformly, reflected by the average reflectance.

Parameters
----------
shots_per_step : int, default 1
    Shots between recorded steps (states, history).
cached_rows : int, default 256
    Form-factor rows kept for patches that shoot again (memory: cached_rows x n floats);
    0 recomputes every row.
ambient : bool, default True
    Whether the radiosities shown (``state["display"]``, kept as ``Solution.states``)
    include the ambient term; the solution's ``radiosity`` never does.
device : bool, default True
    With a stored matrix, shoot in a compiled jax loop on a device copy of it; False reads
    the rows from the stored matrix in numpy, with no copy (when memory is short).

The ``residual`` it records is the unshot radiosity, sum |dB| / sum E.
"""
from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .base import Solver, SolverError
from .kernels import device_arrays, kernel


@kernel()
def shoot(device, b, unshot, count):
    """``count`` shots, each by the patch with the most unshot power: patch j receives
    F_ji dB_i = (A_i / A_j) F_ij dB_i (reciprocity), and T_ji dB_i (row i of T^T).
    ``b``, ``unshot`` : (n, 3); returns them after the shots."""
    import jax
    import jax.numpy as jnp

    rho, tau, a = device["reflectance"], device["transmittance"], device["areas"]

    def body(_, carry):
        b, unshot = carry
        i = jnp.argmax(a * unshot.sum(axis=1))
        shot = unshot[i]
        gain = rho * (a[i] / a * device["factors"][i])[:, None] * shot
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

    def __post_init__(self):
        if not (isinstance(self.shots_per_step, (int, np.integer)) and self.shots_per_step >= 1):
            raise SolverError(f"progressive: shots_per_step is {self.shots_per_step!r}; give >= 1")

    def matrix_copies(self, problem):
        return 1 if problem.matrix is not None and self.device else 0

    def init(self, problem):
        b = problem.emission.copy()
        state = {"radiosity": b, "residual": b.copy(), "shots": 0}
        if problem.matrix is not None and self.device:   # the shots of a step: one compiled loop
            state["device"] = device_arrays(problem, ("factors", "back_transposed"))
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

    def _row(self, problem, state, i):
        if problem.matrix is not None:
            return problem.matrix[i]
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
        # rows one at a time (on demand, or from the stored matrix): the same shots in numpy
        b, unshot = state["radiosity"].copy(), state["residual"].copy()
        irradiance = state["irradiance"].copy()
        areas, rho, tau = problem.areas, problem.reflectance, problem.transmittance
        for _ in range(self.shots_per_step):
            i = int(np.argmax(areas * unshot.sum(axis=1)))
            shot = unshot[i].copy()
            if not shot.any():
                break
            row = self._row(problem, state, i)
            received = (areas[i] / areas * row)[:, None] * shot[None, :]          # F_ji dB_i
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
        # each round of n shots leaves about max(rho + tau) of the unshot power
        worst = float((problem.reflectance + problem.transmittance).max())
        if worst <= 0:
            return 1.0
        return problem.n * math.log(tol) / math.log(worst) / self.shots_per_step

    def unshot(self, problem, state):
        return float((problem.areas[:, None] * state["residual"]).sum())
