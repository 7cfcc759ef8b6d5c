"""The radiosity solution as a differentiable function of emission, reflectance and
transmittance (jax), with its gradient from the adjoint system, not from unrolled steps.

B solves B = E + (rho F + tau T) B, per band (a column of the (n, 3) arrays; rho and tau act
row-wise). For a scalar L(B) with g = dL/dB, the adjoint lambda solves
lambda = g + F^T (rho lambda) + T^T (tau lambda), and then

    dL/dE = lambda,   dL/drho = lambda * (F B),   dL/dtau = lambda * (T B)

(differentiate (I - K) B = E: (I - K) dB = dE + d(rho) (F B) + d(tau) (T B)). Both systems
are solved by the same fixed-point iteration, which converges because the spectral radius
of K is below 1 (rho + tau < 1, rows of F summing to at most 1); reverse-mode
differentiation costs one more solve, whatever the number of parameters.
"""
from __future__ import annotations

import numpy as np

from ..solvers.kernels import float64   # also prosim.design.float64

TOL = 1e-13          # relative change of the iterate at which both solves stop


def radiosity_function(F, T=None, tol: float = TOL, max_steps: int = 100_000):
    """``solve(emission, reflectance, transmittance) -> radiosity``, each (n, 3), jax arrays,
    differentiable in all three by ``jax.grad`` / ``jax.vjp`` (reverse mode).

    Parameters
    ----------
    F : (n, n) float
        Form factors.
    T : (n, n) float, optional
        Back (transmission) factors; without them ``transmittance`` must be zero.
    tol : float
        The iteration stops when the largest change is below ``tol`` times the largest value
        (the error is then at most about tol / (1 - rho)).

    Call it (and ``jax.grad`` of functions of it) inside ``prosim.design.float64()``.
    """
    import jax
    import jax.numpy as jnp

    with float64():
        f = jnp.asarray(np.asarray(F, float))
        t = None if T is None else jnp.asarray(np.asarray(T, float))

    def gathered(b, rho, tau):
        out = rho * (f @ b)
        return out if t is None else out + tau * (t @ b)

    def spread(lam, rho, tau):
        out = f.T @ (rho * lam)
        return out if t is None else out + t.T @ (tau * lam)

    def fixed_point(step, start):
        def unfinished(carry):
            k, _, change = carry
            return (change > tol) & (k < max_steps)

        def advance(carry):
            k, x, _ = carry
            y = step(x)
            change = jnp.max(jnp.abs(y - x)) / jnp.maximum(jnp.max(jnp.abs(y)), 1e-300)
            return k + 1, y, change

        return jax.lax.while_loop(unfinished, advance, (0, start, jnp.inf))[1]

    @jax.custom_vjp
    def solve(emission, reflectance, transmittance):
        return fixed_point(lambda b: emission + gathered(b, reflectance, transmittance),
                           emission)

    def forward(emission, reflectance, transmittance):
        b = solve(emission, reflectance, transmittance)
        return b, (b, reflectance, transmittance)

    def backward(saved, g):
        b, rho, tau = saved
        lam = fixed_point(lambda l: g + spread(l, rho, tau), g)
        d_tau = jnp.zeros_like(tau) if t is None else lam * (t @ b)
        return lam, lam * (f @ b), d_tau

    solve.defvjp(forward, backward)
    return solve
