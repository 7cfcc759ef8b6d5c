"""What the compiled solvers share: jax in float64, the device arrays, K B and the residual.

Each iterative solver's kernel lives in the solver's own file, as a jax function decorated
with :func:`kernel`: compiled on its first call for each static configuration, run in
float64 (the same code runs on a GPU). The kernels take F (and T) once, not one
K = rho F + tau T per band: K B = rho * (F B) + tau * (T B) keeps the memory at one n x n
matrix (two with transmission), and every band is a column of one (n, 3) product. The
arrays go to the device once per solve (:func:`device_arrays`); copying a large F at every
step would cost more than the step.

The device arrays are a dict, and under ``jax.jit`` a dict's keys are static structure: a
kernel asks ``"back" in device`` at trace time, and is compiled once with transmission
and once without. jax is imported only when a kernel first runs (``import prosim`` stays
free of it).
"""
from __future__ import annotations

import functools
import math
from typing import ClassVar

import numpy as np

from .base import Problem, Solver

MATRICES = {"factors": lambda p: p.matrix, "factors_transposed": lambda p: p.matrix.T,
            "back": lambda p: p.back, "back_transposed": lambda p: p.back.T}


def float64():
    """jax's float64 mode, for a block (``with float64(): ...``); the user's own jax
    setting is left alone."""
    import jax
    if hasattr(jax, "enable_x64"):
        return jax.enable_x64(True)
    from jax.experimental import enable_x64  # jax before 0.6
    return enable_x64()


def kernel(*static: str):
    """Decorate a jax function of (device arrays, ...) to run compiled, in float64.

    ``static`` names the keyword arguments that are compile-time constants (each value
    compiles its own version). Arguments are numpy or jax arrays (or dicts of them); the
    results are jax arrays (``np.asarray`` brings them to the host).
    """
    def decorate(function):
        @functools.cache
        def compiled():
            import jax
            return jax.jit(function, static_argnames=static)

        @functools.wraps(function)
        def run(*args, **kwargs):
            with float64():
                return compiled()(*args, **kwargs)
        return run
    return decorate


def device_arrays(problem: Problem, matrices=("factors", "back")) -> dict:
    """The problem's arrays as jax float64 arrays on the device.

    Always "reflectance", "transmittance", "emission" : (n, 3) and "areas" : (n,); then the
    chosen ``matrices``, each (n, n): "factors" (F), "back" (T), "factors_transposed" and
    "back_transposed" (F^T and T^T, contiguous: the columns that shooting and Southwell
    spread along). The back matrices are left out unless some patch transmits.
    """
    import jax

    transmits = problem.back is not None and problem.transmittance.max() > 0
    arrays = {"reflectance": problem.reflectance, "transmittance": problem.transmittance,
              "emission": problem.emission, "areas": problem.areas}
    arrays.update({k: MATRICES[k](problem) for k in matrices
                   if transmits or not k.startswith("back")})
    with float64():
        return {k: jax.device_put(np.ascontiguousarray(v, dtype=np.float64))
                for k, v in arrays.items()}


def gather(device: dict, radiosity):
    """(n, 3) K B = rho (F B) + tau (T B), on the device (inside a kernel)."""
    out = device["reflectance"] * (device["factors"] @ radiosity)
    if "back" in device:
        out = out + device["transmittance"] * (device["back"] @ radiosity)
    return out


def residual(device: dict, radiosity):
    """(n, 3) E + K B - B, on the device (inside a kernel)."""
    return device["emission"] + gather(device, radiosity) - radiosity


class SweepSolver(Solver):
    """A gathering solver whose step is one compiled sweep over the patches.

    Subclasses give ``sweep`` and ``rate``: error digits gained per step in units of
    -log10(spectral bound) (1 for Jacobi, 2 for Gauss-Seidel).
    """

    rate: ClassVar[float] = 1.0

    def sweep(self, device: dict, b: np.ndarray, r: np.ndarray):
        """One step from radiosity ``b`` and its residual ``r``, each (n, 3): the new
        radiosity and its residual (device arrays)."""
        raise NotImplementedError

    def init(self, problem):
        b = problem.emission.copy()
        return {"radiosity": b, "residual": problem.residual(b), "device": device_arrays(problem)}

    def step(self, problem, state):
        b, r = self.sweep(state["device"], state["radiosity"], state["residual"])
        return {**state, "radiosity": np.asarray(b), "residual": np.asarray(r)}

    def steps_needed(self, problem, tol):
        bound = problem.spectral_bound()
        return math.log(tol) / (self.rate * math.log(bound)) if 0 < bound < 1 else 1.0
