"""``gauss_seidel``: sweep the patches in order, each using the newest values of the others.

What the first PROSIM (version 1.5) used. It converges because I - K is strictly
diagonally dominant by rows (F_ii = 0, rows of F sum to at most 1, rho + tau < 1), and
about twice as fast as Jacobi per step. Knobs: none.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from .base import Solver
from .kernels import device_arrays, gauss_seidel_step, residual


@dataclass(frozen=True)
class GaussSeidel(Solver):
    name: ClassVar[str] = "gauss_seidel"
    kind: ClassVar[str] = "gathering"

    def init(self, problem):
        b = problem.emission.copy()
        return {"radiosity": b, "residual": residual(problem, b), "device": device_arrays(problem)}

    def step(self, problem, state):
        b, r = gauss_seidel_step(state["device"], state["radiosity"])
        return {**state, "radiosity": b, "residual": r}

    def steps_needed(self, problem, tol):
        bound = problem.spectral_bound()
        return 0.5 * math.log(tol) / math.log(bound) if 0 < bound < 1 else 1.0
