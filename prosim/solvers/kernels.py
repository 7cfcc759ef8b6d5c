"""The iterative kernels, compiled with jax in float64 (the same code runs on a GPU).

They take F (and T) once, not one K = rho F + tau T per band: K B = rho * (F B) + tau * (T B)
keeps the memory at one n x n matrix (two with transmission), and every band is a column of
one (n, 3) product. Each kernel returns the new iterate and its residual E + K B - B, so the
loop never goes back to numpy for a matrix product. The arrays go to the device once per
solve (:func:`device_arrays`); copying a large F at every step would cost more than the step.
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np


def _float64():
    """jax's float64 mode, for this block only (the user's own jax setting is left alone)."""
    import jax
    if hasattr(jax, "enable_x64"):
        return jax.enable_x64(True)
    from jax.experimental import enable_x64  # jax before 0.6
    return enable_x64()


@lru_cache(maxsize=None)
def _compiled(name: str, transmits: bool):
    import jax
    import jax.numpy as jnp

    def apply(d, b):
        """K B = rho (F B) + tau (T B), (n, 3)."""
        out = d["rho"] * (d["f"] @ b)
        return out + d["tau"] * (d["t"] @ b) if transmits else out

    def residual(d, b):
        return d["e"] + apply(d, b) - b

    def jacobi(d, b, r):
        # B' = E + K B = B + r, and its residual E + K B' - B' = K r: one product per step,
        # and the residual returned is the new iterate's own
        return b + r, apply(d, r)

    def gauss_seidel(d, b, r):
        del r                  # a sweep makes its own residual; the argument keeps one calling form
        # one sweep, in place, patch by patch: B_i <- E_i + sum_j K_ij B_j (K_ii = 0)
        def body(i, b):
            gathered = d["rho"][i] * (d["f"][i] @ b)
            if transmits:
                gathered = gathered + d["tau"][i] * (d["t"][i] @ b)
            return b.at[i].set(d["e"][i] + gathered)
        b = jax.lax.fori_loop(0, b.shape[0], body, b)
        return b, residual(d, b)

    def southwell(d, b, r, count):
        # relax the patch with the most residual power: B_i += r_i, r_j += K_ji r_i
        def body(_, carry):
            b, r = carry
            i = jnp.argmax(d["areas"] * jnp.abs(r).sum(axis=1))
            delta = r[i]
            spread = d["rho"] * d["ft"][i][:, None] * delta
            if transmits:
                spread = spread + d["tau"] * d["tt"][i][:, None] * delta
            return b.at[i].add(delta), (r + spread).at[i].set(0.0)
        return jax.lax.fori_loop(0, count, body, (b, r))

    def shoot(d, b, unshot, count):
        # progressive refinement: the patch with the most unshot power sends it out;
        # patch j receives F_ji dB_i = (A_i / A_j) F_ij dB_i (reciprocity), and T_ji dB_i
        def body(_, carry):
            b, unshot = carry
            a = d["areas"]
            i = jnp.argmax(a * unshot.sum(axis=1))
            shot = unshot[i]
            gain = d["rho"] * (a[i] / a * d["f"][i])[:, None] * shot
            if transmits:
                gain = gain + d["tau"] * d["tt"][i][:, None] * shot
            return b + gain, (unshot + gain).at[i].set(0.0)
        return jax.lax.fori_loop(0, count, body, (b, unshot))

    def cg_system(d, symmetrise):
        """(diag(A / rho) - A F) x = (A / rho) E in every band at once: the patches with
        rho = 0 in a band are known there (B = E) and masked out of that band's system.
        Returns (live (n, 3) bool, the operator, the right-hand side)."""
        live = d["rho"] > 0
        inverse = jnp.where(live, d["areas"][:, None] / jnp.where(live, d["rho"], 1.0), 0.0)

        def exchange(x):            # (A F) x, or its symmetric part
            out = d["areas"][:, None] * (d["f"] @ x)
            return (out + d["f"].T @ (d["areas"][:, None] * x)) / 2 if symmetrise else out

        def operator(x):
            return jnp.where(live, inverse * x - exchange(jnp.where(live, x, 0.0)), 0.0)

        rhs = jnp.where(live, inverse * d["e"] + exchange(jnp.where(live, 0.0, d["e"])), 0.0)
        return live, operator, rhs

    def preconditioned(d, live, r):
        """z = M^-1 r, M = diag(A / rho), the operator's diagonal (F_ii = 0). Preconditioned,
        CG sees the spectrum of I - rho F itself, within [1 - rho_max, 1 + rho_max], however
        unequal the patches' areas (unpreconditioned, 224 against 3.8 in condition number on
        cube_in_cube, whose areas differ 133-fold)."""
        return jnp.where(live, r * jnp.where(live, d["rho"], 0.0) / d["areas"][:, None], 0.0)

    def cg_start(d, symmetrise):
        live, operator, rhs = cg_system(d, symmetrise)
        x = jnp.where(live, d["e"], 0.0)
        r = rhs - operator(x)
        z = preconditioned(d, live, r)
        return {"x": x, "r": r, "p": z, "rz": (r * z).sum(axis=0)}

    def cg(d, s, symmetrise):
        # preconditioned conjugate gradients (Saad 2003, algorithm 9.1), every band at once
        live, operator, _ = cg_system(d, symmetrise)
        q = operator(s["p"])
        pq = (s["p"] * q).sum(axis=0)
        alpha = jnp.where(pq > 0, s["rz"] / jnp.where(pq > 0, pq, 1.0), 0.0)
        x = s["x"] + alpha * s["p"]
        r = s["r"] - alpha * q
        z = preconditioned(d, live, r)
        rz = (r * z).sum(axis=0)
        beta = jnp.where(s["rz"] > 0, rz / jnp.where(s["rz"] > 0, s["rz"], 1.0), 0.0)
        s = {"x": x, "r": r, "p": z + beta * s["p"], "rz": rz}
        b = jnp.where(live, x, d["e"])
        return s, b, residual(d, b)

    def bicgstab_start(d):
        b = d["e"]
        r = d["e"] - (b - apply(d, b))
        one, zero = jnp.ones(3), jnp.zeros_like(b)
        return {"x": b, "r": r, "rhat": r, "p": zero, "v": zero, "rho": one, "alpha": one,
                "omega": one}

    def bicgstab(d, s):
        # van der Vorst (1992), every band at once; a band whose rho_new is 0 (converged or
        # broken down) keeps its state
        def op(x):
            return x - apply(d, x)

        def safe(num, den):
            return jnp.where(den != 0, num / jnp.where(den != 0, den, 1.0), 0.0)

        rho_new = (s["rhat"] * s["r"]).sum(axis=0)
        go = rho_new != 0
        beta = safe(rho_new, s["rho"]) * safe(s["alpha"], s["omega"])
        p = s["r"] + beta * (s["p"] - s["omega"] * s["v"])
        v = op(p)
        alpha = safe(rho_new, (s["rhat"] * v).sum(axis=0))
        h = s["r"] - alpha * v
        tv = op(h)
        omega = safe((tv * h).sum(axis=0), (tv * tv).sum(axis=0))
        new = {"x": s["x"] + alpha * p + omega * h, "r": h - omega * tv, "rhat": s["rhat"],
               "p": p, "v": v, "rho": rho_new, "alpha": alpha, "omega": omega}
        s = {k: jnp.where(go, new[k], s[k]) if k != "rhat" else s[k] for k in s}
        return s, s["x"], residual(d, s["x"])

    kernels = {"jacobi": (jacobi, ()), "gauss_seidel": (gauss_seidel, ()),
               "southwell": (southwell, ()), "shoot": (shoot, ()),
               "cg_start": (cg_start, ("symmetrise",)), "cg": (cg, ("symmetrise",)),
               "bicgstab_start": (bicgstab_start, ()), "bicgstab": (bicgstab, ())}
    function, static = kernels[name]
    return jax.jit(function, static_argnames=static)


def device_arrays(problem, matrices=("f", "t")) -> dict:
    """rho, tau, E, the areas and the chosen ``matrices`` as jax float64 arrays on the device:
    "f" (F), "t" (T, only when some patch transmits), "ft" and "tt" (F^T and T^T, contiguous:
    the columns that shooting and Southwell spread along)."""
    import jax

    transmits = problem.back is not None and problem.transmittance.max() > 0
    arrays = {"rho": problem.reflectance, "tau": problem.transmittance, "e": problem.emission,
              "areas": problem.areas}
    sources = {"f": lambda: problem.matrix, "ft": lambda: problem.matrix.T,
               "t": lambda: problem.back, "tt": lambda: problem.back.T}
    arrays.update({k: sources[k]() for k in matrices if transmits or k[0] != "t"})
    with _float64():
        device = {k: jax.device_put(np.ascontiguousarray(v, dtype=np.float64))
                  for k, v in arrays.items()}
    return {"transmits": transmits, "arrays": device}


def call(name: str, device: dict, *args, **static):
    """Run kernel ``name`` on ``device`` (from :func:`device_arrays`): numpy arrays in,
    device arrays out (convert with ``np.asarray`` when the host needs them)."""
    with _float64():
        return _compiled(name, device["transmits"])(device["arrays"], *args, **static)


def residual(problem, b):
    """(n, 3) E + K B - B, without forming K (numpy: for the solvers without a kernel)."""
    out = problem.emission + problem.reflectance * (problem.matrix @ b) - b
    if problem.back is not None:
        out = out + problem.transmittance * (problem.back @ b)
    return out


class SweepSolver:
    """Mixin for a gathering solver whose step is one compiled kernel. Subclasses set
    ``kernel`` (its name) and ``rate``: error digits gained per step in units of
    -log10(spectral bound) (1 for Jacobi, 2 for Gauss-Seidel)."""

    rate = 1.0
    kernel = ""

    def init(self, problem):
        b = problem.emission.copy()
        return {"radiosity": b, "residual": residual(problem, b), "device": device_arrays(problem)}

    def step(self, problem, state):
        b, r = call(self.kernel, state["device"], state["radiosity"], state["residual"])
        return {**state, "radiosity": np.asarray(b), "residual": np.asarray(r)}

    def steps_needed(self, problem, tol):
        import math
        bound = problem.spectral_bound()
        return math.log(tol) / (self.rate * math.log(bound)) if 0 < bound < 1 else 1.0
