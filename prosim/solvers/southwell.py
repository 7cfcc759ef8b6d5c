"""``southwell``: relax the patch with the largest residual power first (Southwell 1946).

Gathering done greedily: each step sets one patch's residual to zero (B_i += r_i) and adds
its effect to every other residual (r_j += K_ji r_i). A step costs O(n), a sweep's worth of
steps what a Gauss-Seidel sweep costs; it is the gathering twin of progressive refinement.
It keeps a transposed copy of F (its columns contiguous): twice the matrix memory.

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
from .kernels import residual


@dataclass(frozen=True)
class Southwell(Solver):
    per_step: int = 0

    name: ClassVar[str] = "southwell"
    kind: ClassVar[str] = "gathering"

    def __post_init__(self):
        if not (isinstance(self.per_step, (int, np.integer)) and self.per_step >= 0):
            raise SolverError(f"southwell: per_step is {self.per_step!r}; give 0 (a sweep) or more")

    def init(self, problem):
        b = problem.emission.copy()
        # the columns of F (and T) are what a relaxation spreads: keep them contiguous
        columns = np.ascontiguousarray(problem.matrix.T)
        back = None if problem.back is None else np.ascontiguousarray(problem.back.T)
        return {"radiosity": b, "residual": residual(problem, b), "columns": columns,
                "back_columns": back}

    def step(self, problem, state):
        b, r = state["radiosity"].copy(), state["residual"].copy()
        areas, f, t = problem.areas, state["columns"], state["back_columns"]
        rho, tau = problem.reflectance, problem.transmittance
        for _ in range(self.per_step or problem.n):
            i = int(np.argmax(areas * np.abs(r).sum(axis=1)))
            delta = r[i].copy()
            b[i] += delta
            r += rho * f[i][:, None] * delta        # r_j += K_ji delta, every band
            if t is not None:
                r += tau * t[i][:, None] * delta
            r[i] = 0.0
        return {**state, "radiosity": b, "residual": r}

    def steps_needed(self, problem, tol):
        bound = problem.spectral_bound()
        return 0.5 * math.log(tol) / math.log(bound) if 0 < bound < 1 else 1.0
