"""``jacobi``: B <- E + K B, every patch at once (the simplest gathering iteration).

Converges for every physical system: the spectral radius of K is at most max(rho + tau) < 1
(rows of F sum to at most 1), and each step shrinks the error by about that factor.
Knobs: none. The step is one jax-compiled matrix product, all bands at once: B' = B + r,
r' = K r (the new residual, since E + K B' - B' = K r).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from .kernels import SweepSolver, gather, kernel


@kernel()
def jacobi_step(device, b, r):
    """B' = E + K B = B + r, and its residual E + K B' - B' = K r: one product per step
    (the residual returned is the new iterate's own). ``b``, ``r`` : (n, 3)."""
    return b + r, gather(device, r)


@dataclass(frozen=True)
class Jacobi(SweepSolver):
    name: ClassVar[str] = "jacobi"
    kind: ClassVar[str] = "gathering"
    rate: ClassVar[float] = 1.0

    def sweep(self, device, b, r):
        return jacobi_step(device, b, r)
