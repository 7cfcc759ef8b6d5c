"""``direct``: LU-factor I - K and solve (scipy / LAPACK).

One factorisation per distinct band operator (one for all three bands when reflectance and
transmittance are grey), then a solve per band. Exact to rounding (the condition number of
I - K is at most (1 + max rho) / (1 - max rho)); O(n^3) time and O(n^2) memory.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .base import Solver


@dataclass(frozen=True)
class Direct(Solver):
    name: ClassVar[str] = "direct"
    kind: ClassVar[str] = "direct"
    compare_tolerances: ClassVar[tuple] = (None,)

    def matrix_copies(self, problem):
        return 2     # at its peak with coloured bands (prosim bench solvers); 1 when grey

    def init(self, problem):
        return {"radiosity": problem.emission.copy(), "residual": problem.residual(problem.emission),
                "factored": 0}

    def step(self, problem, state):
        from scipy.linalg import lu_factor, lu_solve

        n = problem.n
        b = np.empty((n, 3))
        factors, keys = {}, set()
        for band in range(3):
            key = (problem.reflectance[:, band].tobytes(), problem.transmittance[:, band].tobytes())
            keys.add(key)
            if key not in factors:
                if factors:  # keep one factorisation at a time: n^2 memory, not 3 n^2
                    factors.clear()
                m = problem.operator(band)
                np.negative(m, out=m)
                m[np.diag_indices(n)] += 1.0
                # LAPACK works in column order: factor the transpose, a view, in place
                factors[key] = lu_factor(m.T, overwrite_a=True, check_finite=False)
            b[:, band] = lu_solve(factors[key], problem.emission[:, band], trans=1,
                                  check_finite=False)
        return {"radiosity": b, "residual": problem.residual(b), "factored": len(keys)}
