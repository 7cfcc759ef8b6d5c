"""``gauss_seidel``: sweep the patches in order, each using the newest values of the others.

What the first PROSIM (version 1.5) used. It converges because I - K is strictly
diagonally dominant by rows (F_ii = 0, rows of F sum to at most 1, rho + tau < 1), and
about twice as fast as Jacobi per step. Knobs: none.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from .base import Solver
from .kernels import SweepSolver


@dataclass(frozen=True)
class GaussSeidel(SweepSolver, Solver):
    name: ClassVar[str] = "gauss_seidel"
    kind: ClassVar[str] = "gathering"

    kernel: ClassVar[str] = "gauss_seidel"
    rate: ClassVar[float] = 2.0
