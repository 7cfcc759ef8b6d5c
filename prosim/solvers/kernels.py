"""The iterative kernels, compiled with jax in float64 (the same code runs on a GPU).

They take F (and T) once, not one K = rho F + tau T per band: K B = rho * (F B) + tau * (T B)
keeps the memory at one n x n matrix (two with transmission).
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np


@lru_cache(maxsize=None)
def _compiled(name: str, transmits: bool):
    import jax

    def apply(f, t, rho, tau, b):
        out = rho * (f @ b)
        return out + tau * (t @ b) if transmits else out

    def jacobi(f, t, rho, tau, e, b):
        # one product per step: the residual returned is that of the previous iterate
        # (new - b), an upper bound on the new one's (which is about rho times smaller)
        new = e + apply(f, t, rho, tau, b)
        return new, new - b

    def gauss_seidel(f, t, rho, tau, e, b):
        # one sweep, in place, patch by patch: B_i <- E_i + sum_j K_ij B_j (K_ii = 0)
        def body(i, b):
            gathered = rho[i] * (f[i] @ b)
            if transmits:
                gathered = gathered + tau[i] * (t[i] @ b)
            return b.at[i].set(e[i] + gathered)
        b = jax.lax.fori_loop(0, b.shape[0], body, b)
        return b, e + apply(f, t, rho, tau, b) - b

    return jax.jit({"jacobi": jacobi, "gauss_seidel": gauss_seidel}[name])


def _float64():
    """jax's float64 mode, for this block only (the user's own jax setting is left alone)."""
    import jax
    if hasattr(jax, "enable_x64"):
        return jax.enable_x64(True)
    from jax.experimental import enable_x64  # jax before 0.6
    return enable_x64()


def device_arrays(problem):
    """F, T, rho, tau, E as jax float64 arrays, put on the device once per solve (copying a
    large F at every step would cost more than the step)."""
    import jax

    transmits = problem.back is not None and problem.transmittance.max() > 0
    t = problem.back if transmits else np.zeros((1, 1))
    with _float64():
        arrays = tuple(jax.device_put(np.asarray(a, dtype=np.float64)) for a in
                       (problem.matrix, t, problem.reflectance, problem.transmittance,
                        problem.emission))
    return transmits, arrays


def _call(name, device, b):
    transmits, arrays = device
    with _float64():
        out = _compiled(name, transmits)(*arrays, np.asarray(b, dtype=np.float64))
        return tuple(np.asarray(o) for o in out)


def jacobi_step(device, b):
    """One Jacobi step: (new radiosity (n, 3), the residual of the old one (n, 3));
    ``device`` from :func:`device_arrays`."""
    return _call("jacobi", device, b)


def gauss_seidel_step(device, b):
    """One Gauss-Seidel sweep: (new radiosity, its residual)."""
    return _call("gauss_seidel", device, b)


def residual(problem, b):
    """(n, 3) E + K B - B, without forming K."""
    out = problem.emission + problem.reflectance * (problem.matrix @ b) - b
    if problem.back is not None:
        out = out + problem.transmittance * (problem.back @ b)
    return out



class SweepSolver:
    """Mixin for a gathering solver whose step is one compiled kernel. Subclasses set
    ``sweep`` (a staticmethod ``(device, b) -> (b, residual)``) and ``rate``: error digits
    gained per step in units of -log10(spectral bound) (1 for Jacobi, 2 for Gauss-Seidel)."""

    rate = 1.0

    def init(self, problem):
        b = problem.emission.copy()
        return {"radiosity": b, "residual": residual(problem, b), "device": device_arrays(problem)}

    def step(self, problem, state):
        b, r = self.sweep(state["device"], state["radiosity"])
        return {**state, "radiosity": b, "residual": r}

    def steps_needed(self, problem, tol):
        import math
        bound = problem.spectral_bound()
        return math.log(tol) / (self.rate * math.log(bound)) if 0 < bound < 1 else 1.0
