"""Lighting design: named parts, design variables, photometric quantities, nlopt.

A :class:`LightingModel` holds a scene's patches and form factors, and the design variables:
a scale on the emission of each luminaire group (every patch of a material that emits) and
a scale on the reflectance of each surface group. Its quantities are jax functions of the
variables ``x`` (k,), differentiable through the radiosity solve
(:func:`prosim.design.radiosity_function`).

Photometry: the three bands are radiometric (W/m^2 of radiosity), weighted by the Rec. 709
luminance weights and 683 lm/W, the luminous efficacy at 555 nm. So the illuminance of a
patch is E_v = 683 Y(F B) lux, F B the irradiance arriving at it, and a luminaire's flux is
683 Y(A E) lumens. (A convention: the bands carry no spectrum.)
"""
from __future__ import annotations

import dataclasses
import time

import numpy as np

from ..errors import ProsimError
from ..photometry import LUMINANCE
from .differentiable import float64, radiosity_function

LUMENS_PER_WATT = 683.0


class DesignError(ProsimError, ValueError):
    """A design cannot be stated or cannot be met."""


def part(patches, material: str | None = None, facing=None, within=None) -> np.ndarray:
    """Indices of the patches of a named part: those of ``material`` (a name), facing
    ``facing`` (a direction: normals within 10 degrees of it), with centroids inside
    ``within`` ((lo, hi) corners of a box). An empty part is an error naming what matched."""
    keep = np.ones(patches.n, bool)
    names = [m.name for m in patches.materials]
    if material is not None:
        if material not in names:
            raise DesignError(f"no material {material!r} in {patches.name}; its materials: "
                              f"{', '.join(sorted(set(names)))}")
        keep &= np.array([names[m] == material for m in patches.material])
    if facing is not None:
        d = np.asarray(facing, float)
        keep &= patches.normals @ (d / np.linalg.norm(d)) > np.cos(np.radians(10))
    if within is not None:
        lo, hi = (np.asarray(c, float) for c in within)
        keep &= np.all((patches.centroids >= lo) & (patches.centroids <= hi), axis=1)
    if not keep.any():
        raise DesignError(f"the part (material={material!r}, facing={facing}, within={within}) "
                          f"holds no patch of {patches.name}")
    return np.flatnonzero(keep)


@dataclasses.dataclass(frozen=True)
class Variable:
    """One design variable: a scale on the emission or reflectance of a group of patches."""
    name: str
    kind: str                 # "emission" or "reflectance"
    patches: np.ndarray       # (m,) int
    lower: float
    upper: float
    start: float = 1.0


class LightingModel:
    """Patches, form factors and design variables; quantities as jax functions of x (k,).

    Parameters
    ----------
    patches : Patches
    form_factors : FormFactors
    variables : list of Variable
    """

    def __init__(self, patches, form_factors, variables):
        if not variables:
            raise DesignError("give at least one design variable (a luminaire or a surface)")
        for v in variables:
            if v.kind not in ("emission", "reflectance"):
                raise DesignError(f"variable {v.name!r}: kind {v.kind!r}; give 'emission' or "
                                  "'reflectance'")
            if not (0 <= v.lower <= v.start <= v.upper):
                raise DesignError(f"variable {v.name!r}: need 0 <= lower <= start <= upper, got "
                                  f"{v.lower}, {v.start}, {v.upper}")
            if v.kind == "reflectance":
                top = (patches.reflectance[v.patches] + patches.transmittance[v.patches]).max()
                if v.upper * patches.reflectance[v.patches].max() + \
                        patches.transmittance[v.patches].max() >= 1:
                    raise DesignError(f"variable {v.name!r}: a reflectance scale up to {v.upper} "
                                      f"makes reflectance + transmittance reach 1 (now {top:.2f}); "
                                      "lower its upper bound")
        for kind in ("emission", "reflectance"):
            mine = [v for v in variables if v.kind == kind]
            seen = np.concatenate([v.patches for v in mine]) if mine else np.zeros(0, int)
            if len(np.unique(seen)) < len(seen):
                raise DesignError(f"two {kind} variables share patches: each patch may have "
                                  f"one {kind} scale")
        self.patches, self.form_factors, self.variables = patches, form_factors, list(variables)
        # (n,) 0/1 per variable: a patch's scale is 1 + sum of (x_k - 1) over its variables
        self._members = [np.isin(np.arange(patches.n), v.patches).astype(float) for v in variables]
        self._solve = radiosity_function(form_factors.matrix, form_factors.back)

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return (np.array([v.lower for v in self.variables]),
                np.array([v.upper for v in self.variables]))

    @property
    def start(self) -> np.ndarray:
        return np.array([v.start for v in self.variables])

    def materials(self, x):
        """(emission, reflectance, transmittance), (n, 3) each, at variables ``x``."""
        import jax.numpy as jnp

        p = self.patches
        scales = {"emission": jnp.ones(p.n), "reflectance": jnp.ones(p.n)}
        for value, v, member in zip(x, self.variables, self._members):
            scales[v.kind] = scales[v.kind] + (value - 1.0) * member
        return (jnp.asarray(p.emission) * scales["emission"][:, None],
                jnp.asarray(p.reflectance) * scales["reflectance"][:, None],
                jnp.asarray(p.transmittance))

    def radiosity(self, x):
        """(n, 3) B at ``x``."""
        return self._solve(*self.materials(x))

    def illuminance(self, x):
        """(n,) lux arriving at each patch's front: 683 Y(F B)."""
        import jax.numpy as jnp
        return LUMENS_PER_WATT * (jnp.asarray(self.form_factors.matrix) @ self.radiosity(x)) \
            @ jnp.asarray(LUMINANCE)

    def flux(self, x):
        """Lumens the luminaires emit: 683 sum_i A_i Y(E_i)."""
        import jax.numpy as jnp
        emission = self.materials(x)[0]
        luminance = emission @ jnp.asarray(LUMINANCE)
        return LUMENS_PER_WATT * jnp.asarray(self.patches.areas) @ luminance


def mean_over(values, areas, where):
    """The area-weighted mean of ``values`` (n,) over the patches ``where``."""
    import jax.numpy as jnp
    a = jnp.asarray(areas[where])
    return (a @ values[where]) / a.sum()


SOFTNESS = 2e-3     # of the smooth minimum below: it is below the true one by at most
                    # SOFTNESS * ln(patches), a margin on the safe side


def uniformity(values, areas, where):
    """min / mean of ``values`` (n,) over the patches ``where``, as a smooth lower bound
    (softmin, by log-sum-exp, SOFTNESS of the mean): differentiable, and never above the
    true ratio, so a constraint on it is met by the true one too."""
    from jax.scipy.special import logsumexp

    ratio = values[where] / mean_over(values, areas, where)
    return -SOFTNESS * logsumexp(-ratio / SOFTNESS)


@dataclasses.dataclass
class Outcome:
    """What an optimisation found: the variables, the objective, each constraint's value
    (met when >= 0), and its cost: evaluations of the objective (each with its gradient for
    the gradient methods) and seconds."""
    algorithm: str
    x: np.ndarray
    objective: float
    constraints: dict
    evaluations: int
    seconds: float
    status: str

    feasibility: float = 1e-4

    @property
    def feasible(self) -> bool:
        return all(value >= -self.feasibility for value in self.constraints.values())


def optimise(model: LightingModel, objective, constraints: dict, algorithm: str = "MMA",
             tol: float = 1e-6, max_evaluations: int = 500,
             feasibility: float = 1e-4) -> Outcome:
    """Minimise ``objective(model, x)`` subject to ``constraints``: name -> function
    ``g(model, x)`` (jax, scalar), met when g >= -``feasibility`` (state constraints on the
    scale of 1, e.g. lux / target - 1, so that it is relative), by an nlopt ``algorithm``:
    "SLSQP", "CCSAQ" or "MMA" (gradients from jax), "COBYLA" (derivative-free).

    Measured on the room (a desk target, flux minimised, 4 variables): SLSQP 8 evaluations,
    CCSAQ 9, COBYLA 89, to the same design; nlopt's MMA stopped after 7 at 2.6 times the
    least flux (its xtol test, from an infeasible start, with a linear objective).

    Returns the :class:`Outcome`; a result that does not meet the constraints is a
    DesignError naming every one that falls short, never a silent best effort.
    """
    import jax
    import nlopt

    codes = {"MMA": nlopt.LD_MMA, "CCSAQ": nlopt.LD_CCSAQ, "SLSQP": nlopt.LD_SLSQP,
             "COBYLA": nlopt.LN_COBYLA}
    if algorithm not in codes:
        raise DesignError(f"algorithm {algorithm!r}; give one of {', '.join(codes)}")
    gradient_based = algorithm != "COBYLA"
    lower, upper = model.bounds
    opt = nlopt.opt(codes[algorithm], len(lower))
    opt.set_lower_bounds(lower)
    opt.set_upper_bounds(upper)
    count = {"evaluations": 0, "x": model.start.copy()}

    with float64():
        value_and_grad = jax.jit(jax.value_and_grad(lambda x: objective(model, x)))
        checks = {name: jax.jit(jax.value_and_grad(lambda x, g=g: g(model, x)))
                  for name, g in constraints.items()}

        def wrap(function, sign, counted):
            def evaluate(x, grad):
                if counted:
                    count["evaluations"] += 1
                    count["x"] = np.array(x)
                value, gradient = function(np.asarray(x))
                if grad.size > 0:
                    grad[:] = sign * np.asarray(gradient)
                return sign * float(value)
            return evaluate

        opt.set_min_objective(wrap(value_and_grad, 1.0, True))
        for function in checks.values():           # nlopt wants c(x) <= 0
            opt.add_inequality_constraint(wrap(function, -1.0, False), 0.1 * feasibility)
        opt.set_xtol_rel(tol)
        opt.set_ftol_rel(tol * 1e-2)
        opt.set_maxeval(max_evaluations)
        start = time.perf_counter()
        try:
            x = opt.optimize(model.start.copy())
            status = None
        except nlopt.RoundoffLimited:   # no progress possible (an infeasible target, often)
            x, status = count["x"], "roundoff-limited"
        seconds = time.perf_counter() - start
        values = {name: float(f(x)[0]) for name, f in checks.items()}
        final = float(value_and_grad(x)[0])
    status = status or {1: "success", 2: "stop value", 3: "ftol", 4: "xtol",
                        5: "max evaluations", 6: "max time"}.get(opt.last_optimize_result(),
                                                                 str(opt.last_optimize_result()))
    outcome = Outcome(algorithm, np.asarray(x), final, values, count["evaluations"], seconds,
                      status, feasibility)
    if not outcome.feasible:
        short = ", ".join(f"{name!r} falls short by {-value:.4g}" for name, value in
                          sorted(values.items(), key=lambda item: item[1])
                          if value < -feasibility)
        raise DesignError(f"{algorithm} found no design meeting the constraints: {short} at "
                          f"the best point (variables {np.round(x, 4).tolist()} within bounds "
                          f"{lower.tolist()} .. {upper.tolist()}); relax the target or widen "
                          "the bounds")
    if not gradient_based:
        outcome.status += " (derivative-free)"
    return outcome
