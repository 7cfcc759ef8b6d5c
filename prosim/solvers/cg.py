"""``cg``: conjugate gradients on the symmetrised system.

With reciprocity (A_i F_ij = A_j F_ji) and no transmission, multiplying (I - rho F) B = E by
diag(A / rho) gives (diag(A / rho) - A F) B = (A / rho) E, whose matrix is symmetric and,
as rho < 1, strictly diagonally dominant: positive definite. CG, preconditioned by that
matrix's diagonal A / rho, converges as on I - rho F itself, whose condition number is at
most (1 + rho_max) / (1 - rho_max): in about sqrt of it steps per digit, whatever the
patches' areas. Patches with rho = 0 are solved outright (B = E) and removed first.

Where the factors are not reciprocal (a hemicube's, or any with transmission) the system is
not symmetric: ``cg`` says so and BiCGSTAB (``nonsymmetric="bicgstab"``) is used instead,
or ``nonsymmetric="symmetrise"`` averages A F with its transpose first (a repair, recorded).
All three bands iterate together, as the columns of (n, 3) arrays, in compiled jax steps.

Parameters
----------
nonsymmetric : {"bicgstab", "symmetrise", "error"}, default "bicgstab"
reciprocity_tolerance : float, default 1e-9
    Largest relative asymmetry of A F still treated as symmetric.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..bounds import Knob
from .base import Solver, SolverError
from .kernels import device_arrays, gather, kernel, residual

CHOICES = ("bicgstab", "symmetrise", "error")


def cg_system(device, symmetrise):
    """(diag(A / rho) - A F) x = (A / rho) E in every band at once: the patches with rho = 0
    in a band are known there (B = E) and masked out of that band's system.

    Returns
    -------
    live : (n, 3) bool
    operator : function of an (n, 3) x
    rhs : (n, 3) float
    """
    import jax.numpy as jnp

    rho, areas, f = device["reflectance"], device["areas"], device["factors"]
    live = rho > 0
    inverse = jnp.where(live, areas[:, None] / jnp.where(live, rho, 1.0), 0.0)

    def exchange(x):            # (A F) x, or its symmetric part
        out = areas[:, None] * (f @ x)
        return (out + f.T @ (areas[:, None] * x)) / 2 if symmetrise else out

    def operator(x):
        return jnp.where(live, inverse * x - exchange(jnp.where(live, x, 0.0)), 0.0)

    e = device["emission"]
    rhs = jnp.where(live, inverse * e + exchange(jnp.where(live, 0.0, e)), 0.0)
    return live, operator, rhs


def preconditioned(device, live, r):
    """(n, 3) z = M^-1 r, M = diag(A / rho), the operator's diagonal (F_ii = 0).

    Preconditioned, CG sees the spectrum of I - rho F itself, within
    [1 - rho_max, 1 + rho_max], however unequal the patches' areas (unpreconditioned, 224
    against 3.8 in condition number on cube_in_cube, whose areas differ 133-fold)."""
    import jax.numpy as jnp

    rho = device["reflectance"]
    return jnp.where(live, r * jnp.where(live, rho, 0.0) / device["areas"][:, None], 0.0)


@kernel("symmetrise")
def cg_start(device, symmetrise):
    """The Krylov state of CG from x = E: x, r, p : (n, 3); rz : (3,)."""
    import jax.numpy as jnp

    live, operator, rhs = cg_system(device, symmetrise)
    x = jnp.where(live, device["emission"], 0.0)
    r = rhs - operator(x)
    z = preconditioned(device, live, r)
    return {"x": x, "r": r, "p": z, "rz": (r * z).sum(axis=0)}


@kernel("symmetrise")
def cg_iteration(device, s, symmetrise):
    """Preconditioned conjugate gradients (Saad 2003, algorithm 9.1), every band at once:
    the new Krylov state, the radiosity (n, 3) and its residual (n, 3)."""
    import jax.numpy as jnp

    live, operator, _ = cg_system(device, symmetrise)
    q = operator(s["p"])
    pq = (s["p"] * q).sum(axis=0)
    alpha = jnp.where(pq > 0, s["rz"] / jnp.where(pq > 0, pq, 1.0), 0.0)
    x = s["x"] + alpha * s["p"]
    r = s["r"] - alpha * q
    z = preconditioned(device, live, r)
    rz = (r * z).sum(axis=0)
    beta = jnp.where(s["rz"] > 0, rz / jnp.where(s["rz"] > 0, s["rz"], 1.0), 0.0)
    s = {"x": x, "r": r, "p": z + beta * s["p"], "rz": rz}
    b = jnp.where(live, x, device["emission"])
    return s, b, residual(device, b)


@kernel()
def bicgstab_start(device):
    """The Krylov state of BiCGSTAB from x = E: x, r, rhat, p, v : (n, 3); rho, alpha,
    omega : (3,)."""
    import jax.numpy as jnp

    b = device["emission"]
    r = device["emission"] - (b - gather(device, b))
    one, zero = jnp.ones(3), jnp.zeros_like(b)
    return {"x": b, "r": r, "rhat": r, "p": zero, "v": zero, "rho": one, "alpha": one,
            "omega": one}


@kernel()
def bicgstab_iteration(device, s):
    """BiCGSTAB (van der Vorst 1992) on (I - K) B = E, every band at once; a band whose
    rho_new is 0 (converged or broken down) keeps its state. Returns the new Krylov state,
    the radiosity (n, 3) and its residual (n, 3)."""
    import jax.numpy as jnp

    def op(x):
        return x - gather(device, x)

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
    return s, s["x"], residual(device, s["x"])


KRYLOV = {"cg": (cg_start, cg_iteration), "bicgstab": (bicgstab_start, bicgstab_iteration)}


@dataclass(frozen=True)
class ConjugateGradient(Solver):
    nonsymmetric: str = "bicgstab"
    reciprocity_tolerance: float = 1e-9

    name: ClassVar[str] = "cg"
    kind: ClassVar[str] = "gathering"
    knobs: ClassVar[dict[str, Knob]] = {
        "nonsymmetric": Knob(choices=CHOICES),
        "reciprocity_tolerance": Knob(0, 1, why="the relative asymmetry of A F taken as "
                                      "reciprocal")}

    def init(self, problem):
        asymmetry = _asymmetry(problem.matrix, problem.areas)
        transmits = problem.back is not None and problem.transmittance.max() > 0
        symmetric = asymmetry <= self.reciprocity_tolerance and not transmits
        if not symmetric and self.nonsymmetric == "error":
            raise SolverError(f"cg needs reciprocal form factors without transmission; these have "
                              f"asymmetry {asymmetry:.2e}{' and transmission' if transmits else ''}: "
                              "use nonsymmetric='bicgstab' or 'symmetrise'")
        mode = "cg" if symmetric else ("cg" if self.nonsymmetric == "symmetrise" and not transmits
                                       else "bicgstab")
        device = device_arrays(problem)
        symmetrise = {"symmetrise": self.nonsymmetric == "symmetrise"} if mode == "cg" else {}
        b = problem.emission.copy()
        start, _ = KRYLOV[mode]
        return {"radiosity": b, "residual": problem.residual(b), "mode": mode,
                "asymmetry": asymmetry, "device": device, "symmetrise": symmetrise,
                "krylov": start(device, **symmetrise)}

    def step(self, problem, state):
        """One iteration of the Krylov method, every band at once (compiled with jax)."""
        _, iteration = KRYLOV[state["mode"]]
        krylov, b, r = iteration(state["device"], state["krylov"], **state["symmetrise"])
        return {**state, "radiosity": np.asarray(b), "residual": np.asarray(r), "krylov": krylov}

    def steps_needed(self, problem, tol):
        return 1.0  # Krylov methods: a few dozen steps at most for these well-conditioned systems


def _asymmetry(matrix, areas, block=1024):
    """max |A_i F_ij - A_j F_ji| / max A_i F_ij, in blocks of rows (no n^2 temporaries)."""
    worst = largest = 0.0
    for start in range(0, len(areas), block):
        rows = slice(start, start + block)
        mine = areas[rows, None] * matrix[rows]
        theirs = (areas[:, None] * matrix[:, rows]).T
        worst = max(worst, float(np.abs(mine - theirs).max()))
        largest = max(largest, float(mine.max()))
    return worst / max(largest, 1e-300)
