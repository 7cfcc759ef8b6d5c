"""``jacobi``: B <- E + K B, every patch at once (the simplest gathering iteration).

Converges for every physical system: the spectral radius of K is at most max(rho + tau) < 1
(rows of F sum to at most 1), and each step shrinks the error by about that factor.
Knobs: none. The step is one jax-compiled matrix product, all bands at once: B' = B + r,
r' = K r (the new residual, since E + K B' - B' = K r).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from .base import Solver
from .kernels import SweepSolver


@dataclass(frozen=True)
class Jacobi(SweepSolver, Solver):
    name: ClassVar[str] = "jacobi"
    kind: ClassVar[str] = "gathering"

    kernel: ClassVar[str] = "jacobi"
    rate: ClassVar[float] = 1.0
