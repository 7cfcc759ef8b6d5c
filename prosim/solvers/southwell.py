"""``southwell``: relax the patch with the largest residual power first (Southwell 1946).

Gathering done greedily: each step sets one patch's residual to zero (B_i += r_i) and adds
its effect to every other residual (r_j += K_ji r_i). A step costs O(n), a sweep's worth of
steps what a Gauss-Seidel sweep costs; it is the gathering twin of progressive refinement.
It keeps a transposed copy of F (its columns contiguous): twice the matrix memory. The
relaxations of a step run in one compiled jax loop.

Parameters
----------
per_step : int, default 0
    Relaxations per recorded step; 0 means n (one sweep's worth).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .base import Solver, SolverError
from .kernels import call, device_arrays, residual


@dataclass(frozen=True)
class Southwell(Solver):
    per_step: int = 0

    name: ClassVar[str] = "southwell"
    kind: ClassVar[str] = "gathering"

    def __post_init__(self):
        if not (isinstance(self.per_step, (int, np.integer)) and self.per_step >= 0):
            raise SolverError(f"southwell: per_step is {self.per_step!r}; give 0 (a sweep) or more")

    def matrix_copies(self, problem):
        return 2     # F^T on the device, built from a numpy transpose

    def init(self, problem):
        b = problem.emission.copy()
        # the columns of F (and T) are what a relaxation spreads: kept contiguous (F^T)
        return {"radiosity": b, "residual": residual(problem, b),
                "device": device_arrays(problem, ("ft", "tt"))}

    def step(self, problem, state):
        b, r = call("southwell", state["device"], state["radiosity"], state["residual"],
                    self.per_step or problem.n)
        return {**state, "radiosity": np.asarray(b), "residual": np.asarray(r)}

    def steps_needed(self, problem, tol):
        bound = problem.spectral_bound()
        return 0.5 * math.log(tol) / math.log(bound) if 0 < bound < 1 else 1.0
