"""``jacobi``: B <- E + K B, every patch at once (the simplest gathering iteration).

Converges for every physical system: the spectral radius of K is at most max(rho + tau) < 1
(rows of F sum to at most 1), and each step shrinks the error by about that factor.
Knobs: none. The step is a jax-compiled matrix product, all bands at once.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

from .base import Solver
from .kernels import device_arrays, jacobi_step, residual


@dataclass(frozen=True)
class Jacobi(Solver):
    name: ClassVar[str] = "jacobi"
    kind: ClassVar[str] = "gathering"

    def init(self, problem):
        b = problem.emission.copy()
        return {"radiosity": b, "residual": residual(problem, b), "device": device_arrays(problem)}

    def step(self, problem, state):
        b, r = jacobi_step(state["device"], state["radiosity"])
        return {**state, "radiosity": b, "residual": r}

    def steps_needed(self, problem, tol):
        bound = problem.spectral_bound()
        return math.log(tol) / math.log(bound) if 0 < bound < 1 else 1.0
