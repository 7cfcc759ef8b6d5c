"""Form-factor knobs for the least time under an error bound, chosen by nlopt.

On a calibration scene with a reference solution, each setting of a method's knobs has a
time (its matrix's seconds) and an error (the RMS luminance error of its radiosity, as
``prosim compare`` measures it). :func:`tune` minimises the time subject to error <= bound
with nlopt's COBYLA, derivative-free: neither is differentiable in the knobs, which are
integers. The variables are log2 of each knob, rounded to an integer knob value at each
evaluation, within the method's ``tuning_ranges`` (``nusselt``: points 1..16 and rays
64..8192) or those given; each distinct setting is measured once and remembered, so the
optimiser sees a deterministic, piecewise constant problem. The answer is the fastest
feasible setting it measured.
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np

from ..formfactors import METHODS, form_factors, get_method
from ..photometry import luminance_error
from ..solvers import exact_solution
from .lighting import DesignError

# knob values a method would round anyway, rounded here first, so one setting is one key
SNAP = {"points": lambda value: math.ceil(math.sqrt(value)) ** 2}   # a k x k Gauss rule


@dataclasses.dataclass
class Tuned:
    """The fastest setting found within the bound, its seconds and error, and every setting
    measured (knobs, seconds, error) in the order nlopt asked for them."""
    method: str
    knobs: dict
    seconds: float
    error: float
    evaluations: int
    measured: list


def tune(patches, reference, method: str = "nusselt", ranges: dict | None = None,
         error_bound: float = 0.05, start: dict | None = None, max_evaluations: int = 30,
         progress: bool = False) -> Tuned:
    """The ``method`` knobs (within ``ranges``: name -> (lo, hi); default: the method's
    ``tuning_ranges``) that compute ``patches``' form factors fastest with a radiosity RMS
    error within ``error_bound`` of ``reference`` (a Solution on the same patches).
    ``start``: the first knobs (default: the method's). Raises DesignError when the method
    has no ranges and none are given, or when no measured setting met the bound."""
    default = get_method(method)
    if ranges is None:
        ranges = METHODS[method].tuning_ranges
    if not ranges:
        raise DesignError(f"{method} declares no tuning_ranges; give ranges, knob -> (lo, hi)")
    import nlopt

    names = list(ranges)
    lower = np.array([math.log2(ranges[k][0]) for k in names])
    upper = np.array([math.log2(ranges[k][1]) for k in names])
    start = start or {k: getattr(default, k) for k in names}
    x0 = np.clip([math.log2(start[k]) for k in names], lower, upper)
    memo: dict[tuple, tuple[float, float]] = {}
    measured = []

    def measure(x):
        knobs = {k: SNAP.get(k, int)(int(round(2 ** v))) for k, v in zip(names, x)}
        key = tuple(knobs.values())
        if key not in memo:
            begin = time.perf_counter()
            F = form_factors(patches, method, **knobs)
            seconds = time.perf_counter() - begin
            error = luminance_error(exact_solution(patches, F).radiosity, reference)[0]
            memo[key] = (seconds, error)
            measured.append((knobs, seconds, error))
            if progress:
                print(f"  {knobs}: {seconds:.2f} s, RMS error {error:.2e}", flush=True)
        return memo[key]

    opt = nlopt.opt(nlopt.LN_COBYLA, len(names))
    opt.set_lower_bounds(lower)
    opt.set_upper_bounds(upper)
    opt.set_min_objective(lambda x, grad: measure(x)[0])
    opt.add_inequality_constraint(lambda x, grad: measure(x)[1] / error_bound - 1, 1e-3)
    opt.set_initial_step(np.full(len(names), 1.0))      # a factor of 2 in each knob
    opt.set_xtol_abs(0.25)                               # below that, rounding repeats
    opt.set_maxeval(max_evaluations)
    try:
        opt.optimize(x0)
    except nlopt.RoundoffLimited:
        pass                  # the best measured setting below is the answer either way
    feasible = [m for m in measured if m[2] <= error_bound]
    if not feasible:
        best = min(measured, key=lambda m: m[2])
        raise DesignError(f"no {method} setting measured reaches an RMS error of "
                          f"{error_bound:g}; the best, {best[0]}, had {best[2]:.3g}. Widen "
                          f"the knobs' ranges {ranges} or allow more error")
    knobs, seconds, error = min(feasible, key=lambda m: m[1])
    return Tuned(method, knobs, seconds, error, len(measured), measured)
