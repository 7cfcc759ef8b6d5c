"""``gauss_seidel``: sweep the patches in order, each using the newest values of the others.

What the first PROSIM (version 1.5) used. It converges because I - K is strictly
diagonally dominant by rows (F_ii = 0, rows of F sum to at most 1, rho + tau < 1), and
about twice as fast as Jacobi per step. Knobs: none.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from .kernels import SweepSolver, kernel, residual


@kernel()
def gauss_seidel_sweep(device, b):
    """One sweep, in place, patch by patch: B_i <- E_i + sum_j K_ij B_j (K_ii = 0).
    ``b`` : (n, 3); returns the new radiosity and its residual."""
    import jax

    rho, tau, f = device["reflectance"], device["transmittance"], device["factors"]

    def body(i, b):
        gathered = rho[i] * (f[i] @ b)
        if "back" in device:
            gathered = gathered + tau[i] * (device["back"][i] @ b)
        return b.at[i].set(device["emission"][i] + gathered)
    b = jax.lax.fori_loop(0, b.shape[0], body, b)
    return b, residual(device, b)


@dataclass(frozen=True)
class GaussSeidel(SweepSolver):
    name: ClassVar[str] = "gauss_seidel"
    kind: ClassVar[str] = "gathering"
    rate: ClassVar[float] = 2.0

    def sweep(self, device, b, r):
        return gauss_seidel_sweep(device, b)     # a sweep makes its own residual
