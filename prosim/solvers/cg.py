"""``cg``: conjugate gradients on the symmetrised system.

With reciprocity (A_i F_ij = A_j F_ji) and no transmission, multiplying (I - rho F) B = E by
diag(A / rho) gives (diag(A / rho) - A F) B = (A / rho) E, whose matrix is symmetric and,
as rho < 1, strictly diagonally dominant: positive definite. CG converges in about
sqrt(condition) steps. Patches with rho = 0 are solved outright (B = E) and removed first.

Where the factors are not reciprocal (a hemicube's, or any with transmission) the system is
not symmetric: ``cg`` says so and BiCGSTAB (``nonsymmetric="bicgstab"``) is used instead,
or ``nonsymmetric="symmetrise"`` averages A F with its transpose first (a repair, recorded).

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

from .base import Solver, SolverError

CHOICES = ("bicgstab", "symmetrise", "error")


@dataclass(frozen=True)
class ConjugateGradient(Solver):
    nonsymmetric: str = "bicgstab"
    reciprocity_tolerance: float = 1e-9

    name: ClassVar[str] = "cg"
    kind: ClassVar[str] = "gathering"

    def __post_init__(self):
        if self.nonsymmetric not in CHOICES:
            raise SolverError(f"cg: nonsymmetric is {self.nonsymmetric!r}; one of "
                              f"{', '.join(CHOICES)}")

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
        b = problem.emission.copy()
        return {"radiosity": b, "residual": problem.residual(b), "mode": mode,
                "asymmetry": asymmetry, "x": [None, None, None]}

    def step(self, problem, state):
        """One iteration of the Krylov method in every band."""
        b = state["radiosity"].copy()
        xs = list(state["x"])
        for band in range(3):
            xs[band] = self._iterate(problem, band, state["mode"], xs[band])
            b[:, band] = xs[band]["x"]
        return {**state, "radiosity": b, "residual": problem.residual(b), "x": xs}

    def _iterate(self, problem, band, mode, s):
        """One iteration in one band; the matrices are applied, never formed (memory n^2)."""
        rho = problem.reflectance[:, band]
        tau = problem.transmittance[:, band]
        e = problem.emission[:, band]
        f, t, a = problem.matrix, problem.back, problem.areas
        if s is None:
            if mode == "cg":
                live = rho > 0
                symmetrise = self.nonsymmetric == "symmetrise"

                def exchange(x_full):      # (A F) x, or its symmetric part
                    out = a * (f @ x_full)
                    return (out + f.T @ (a * x_full)) / 2 if symmetrise else out

                def apply(x):              # (diag(A / rho) - A F) restricted to live patches
                    full = np.zeros(problem.n)
                    full[live] = x
                    return a[live] / rho[live] * x - exchange(full)[live]

                # unknowns: patches that reflect; the others are B = E (a known right side)
                known = np.where(live, 0.0, e)
                rhs = a[live] / rho[live] * e[live] + exchange(known)[live]
                x = e[live].copy()
                r = rhs - apply(x)
                s = {"mode": mode, "apply": apply, "live": live, "r": r, "p": r.copy(), "xl": x,
                     "rr": float(r @ r), "e": e, "x": e.copy()}
            else:
                def apply(x):              # (I - rho F - tau T) x
                    out = x - rho * (f @ x)
                    return out - tau * (t @ x) if t is not None else out

                x = e.copy()
                r = e - apply(x)
                s = {"mode": mode, "apply": apply, "x": x, "r": r, "rhat": r.copy(),
                     "p": np.zeros_like(r), "v": np.zeros_like(r), "rho": 1.0, "alpha": 1.0,
                     "omega": 1.0}
            return s
        s = dict(s)
        if s["mode"] == "cg":
            if s["rr"] == 0:
                return s
            q = s["apply"](s["p"])
            alpha = s["rr"] / float(s["p"] @ q)
            s["xl"] = s["xl"] + alpha * s["p"]
            s["r"] = s["r"] - alpha * q
            rr = float(s["r"] @ s["r"])
            s["p"] = s["r"] + rr / s["rr"] * s["p"]
            s["rr"] = rr
            x = s["e"].copy()
            x[s["live"]] = s["xl"]
            s["x"] = x
            return s
        # BiCGSTAB (van der Vorst 1992)
        rho_new = float(s["rhat"] @ s["r"])
        if rho_new == 0:
            return s
        beta = rho_new / s["rho"] * s["alpha"] / s["omega"]
        s["p"] = s["r"] + beta * (s["p"] - s["omega"] * s["v"])
        s["v"] = s["apply"](s["p"])
        s["alpha"] = rho_new / float(s["rhat"] @ s["v"])
        h = s["r"] - s["alpha"] * s["v"]
        tv = s["apply"](h)
        tt = float(tv @ tv)
        s["omega"] = float(tv @ h) / tt if tt > 0 else 0.0
        s["x"] = s["x"] + s["alpha"] * s["p"] + s["omega"] * h
        s["r"] = h - s["omega"] * tv
        s["rho"] = rho_new
        return s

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
