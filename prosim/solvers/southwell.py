"""``southwell``: relax the patch with the largest residual power first (Southwell 1946).

Gathering done greedily: each step sets one patch's residual to zero (B_i += r_i) and adds
its effect to every other residual (r_j += K_ji r_i). A step costs O(n), a sweep's worth of
steps what a Gauss-Seidel sweep costs; it is the gathering twin of progressive refinement.
It keeps a transposed copy of F (its columns contiguous): twice the matrix memory. The
relaxations of a step run in one compiled jax loop.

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

from ..bounds import Knob
from .base import Solver
from .kernels import device_arrays, kernel


@kernel()
def relax(device, b, r, count):
    """``count`` relaxations of the patch with the most residual power: B_i += r_i,
    r_j += K_ji r_i (the column i of K: row i of F^T and T^T). ``b``, ``r`` : (n, 3)."""
    import jax
    import jax.numpy as jnp

    rho, tau = device["reflectance"], device["transmittance"]

    def body(_, carry):
        b, r = carry
        i = jnp.argmax(device["areas"] * jnp.abs(r).sum(axis=1))
        delta = r[i]
        spread = rho * device["factors_transposed"][i][:, None] * delta
        if "back_transposed" in device:
            spread = spread + tau * device["back_transposed"][i][:, None] * delta
        return b.at[i].add(delta), (r + spread).at[i].set(0.0)
    return jax.lax.fori_loop(0, count, body, (b, r))


@dataclass(frozen=True)
class Southwell(Solver):
    per_step: int = 0

    name: ClassVar[str] = "southwell"
    kind: ClassVar[str] = "gathering"
    knobs: ClassVar[dict[str, Knob]] = {"per_step": Knob(
        0, 10 ** 9, integer=True, why="relaxations a step; 0: one sweep, n of them")}

    def matrix_copies(self, problem):
        return 2     # F^T on the device, built from a numpy transpose

    def init(self, problem):
        b = problem.emission.copy()
        return {"radiosity": b, "residual": problem.residual(b),
                "device": device_arrays(problem, ("factors_transposed", "back_transposed"))}

    def step(self, problem, state):
        b, r = relax(state["device"], state["radiosity"], state["residual"],
                     self.per_step or problem.n)
        return {**state, "radiosity": np.asarray(b), "residual": np.asarray(r)}

    def steps_needed(self, problem, tol):
        bound = problem.spectral_bound()
        return 0.5 * math.log(tol) / math.log(bound) if 0 < bound < 1 else 1.0
