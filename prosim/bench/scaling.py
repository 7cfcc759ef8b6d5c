"""``prosim bench scaling``: time and memory against patch count, with fitted exponents.

The case is the cube around a cube (``prosim.testing.unit_cube(k, inner=0.5)``: 7.5 k^2
patches, every one lit, reflectance 0.7, the inner cube blocking), from about 100 to 20 000
patches. Per size, each in a process of its own: the hemicube (resolution 32) matrix,
``analytic`` (up to ``PAIRWISE_LIMIT`` patches: every pair), ``jacobi`` and ``direct``
(up to ``DIRECT_UP_TO``) to a residual of 1e-6, with time and the rise of the process's
resident-memory peak. Then ``progressive`` with no matrix (hemicube rows on demand) at and
beyond the largest, for ``SHOTS`` shots (time a shot, and memory). Exponents: least squares
of log time (or memory) on log patches over the sizes from 700 patches on (below, fixed
costs dominate).
And where a stored matrix stops fitting in this machine's memory.
"""
from __future__ import annotations

import os

import numpy as np

from ..formfactors import form_factors, get_method
from ..materials import Material
from ..memory import available, in_fresh_process, measured
from ..quick import quick as quick_mode
from ..records import Patches
from ..solvers import get_solver, solve
from ..solvers.base import make_problem
from ..testing import unit_cube
from .readme import caption, minutes, thousands

SIDES = (4, 6, 10, 16, 24, 36, 52)          # 120 .. 20 280 patches
QUICK_SIDES = (4, 6, 10, 16)                # 120 .. 1 920
MATRIX_FREE_SIDES = (52, 74)                # 20 280, 41 070 patches
QUICK_MATRIX_FREE_SIDES = (16, 24)
PAIRWISE_LIMIT = 5000
DIRECT_UP_TO = 5000
FIT_FROM = 700
TOL = 1e-6
SHOTS, QUICK_SHOTS, SHOTS_PER_STEP = 4000, 1000, 200


def cube_case(side: int):
    """The lit cube around a cube: (7.5 side^2) patches."""
    cube = unit_cube(side, inner=0.5)
    lit = Material("lit grey", reflectance=(0.7,) * 3, emission=(1.0,) * 3)
    return Patches.from_corners(cube.vertices, cube.corners, np.zeros(cube.n, int), [lit])


def _timed(work):
    """(result, seconds, memory peak rise in bytes; nan where there is no such figure)."""

    result, seconds, rise = measured(work)
    return result, seconds, float("nan") if rise is None else rise


def _one_size(side: int) -> dict:
    """Every stored-matrix measure at one size (run in a fresh process)."""
    patches = cube_case(side)
    row = {"patches": patches.n}
    F, row["hemicube s"], row["hemicube bytes"] = _timed(
        lambda: form_factors(patches, "hemicube", resolution=32))
    if patches.n <= PAIRWISE_LIMIT:
        _, row["analytic s"], row["analytic bytes"] = _timed(
            lambda: form_factors(patches, "analytic"))
    solve(patches, F, "jacobi", tol=1e-2)                      # compile (not counted)
    solution, row["jacobi s"], row["jacobi bytes"] = _timed(
        lambda: solve(patches, F, "jacobi", tol=TOL, max_steps=100_000))
    row["jacobi steps"] = solution.steps
    if patches.n <= DIRECT_UP_TO:
        _, row["direct s"], row["direct bytes"] = _timed(lambda: solve(patches, F, "direct"))
    return row


def _matrix_free(side: int, shots: int) -> dict:
    """``shots`` shots of progressive refinement with no matrix (hemicube rows on demand),
    stepped by hand: a fixed amount of work, where ``solve`` would run to a tolerance."""
    patches = cube_case(side)
    problem = make_problem(patches, None, get_method("hemicube", resolution=32))
    solver = get_solver("progressive", shots_per_step=SHOTS_PER_STEP)

    def shoot():
        state = solver.init(problem)
        first = solver.unshot(problem, state)
        for _ in range(shots // SHOTS_PER_STEP):
            state = solver.step(problem, state)
        return solver.unshot(problem, state) / first
    unshot, seconds, extra = _timed(shoot)
    return {"patches": patches.n, "progressive s": seconds, "progressive bytes": extra,
            "shots": shots, "unshot after": unshot, "matrix would take": 8 * patches.n ** 2}


def fitted_exponent(patches, values) -> float:
    """The slope of log(values) on log(patches) over the sizes from FIT_FROM on (nan when
    fewer than two)."""
    patches, values = np.asarray(patches, float), np.asarray(values, float)
    keep = (patches >= FIT_FROM) & np.isfinite(values) & (values > 0)
    if keep.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(patches[keep]), np.log(values[keep]), 1)[0])


def bench_scaling(quick=False) -> dict:

    quick = quick or quick_mode()
    sides = QUICK_SIDES if quick else SIDES
    free = available()
    print(f"prosim bench scaling: the lit cube around a cube; hemicube 32; to residual {TOL:g}; "
          f"{os.cpu_count()} cores, {free / 2 ** 30:.1f} GiB available; each size in a process "
          "of its own; MiB = the rise of the process's memory peak", flush=True)
    columns = ("hemicube", "analytic", "jacobi", "direct")
    print(f"{'patches':>8s} " + " ".join(f"{c + ' s':>11s} {'MiB':>7s}" for c in columns)
          + f" {'jacobi steps':>12s}", flush=True)
    rows = []
    for side in sides:
        row = in_fresh_process(_one_size, side)
        rows.append(row)
        cells = []
        for c in columns:
            s, b = row.get(f"{c} s"), row.get(f"{c} bytes")
            cells.append(f"{'-':>11s} {'-':>7s}" if s is None else f"{s:11.2f} {b / 2 ** 20:7.0f}")
        print(f"{row['patches']:8d} " + " ".join(cells) + f" {row['jacobi steps']:12d}", flush=True)
    n = [r["patches"] for r in rows]
    exponents = {}
    for c in columns:
        exponents[f"{c} time"] = fitted_exponent(n, [r.get(f"{c} s", np.nan) for r in rows])
        exponents[f"{c} memory"] = fitted_exponent(n, [r.get(f"{c} bytes", np.nan) for r in rows])
    print("fitted exponents (time or memory ~ patches^p, from "
          f"{FIT_FROM} patches on): " + ", ".join(f"{k} {v:.2f}" for k, v in exponents.items()
                                                  if np.isfinite(v)))
    # one matrix, and the solver's copy of it (auto plans with 80 % of what is available)
    fits = int(np.sqrt(0.8 * free / (2 * 8)))
    print(f"a stored matrix and the solver's copy of it (16 n^2 bytes) fit up to about {fits} "
          f"patches in the {free / 2 ** 30:.1f} GiB available here; beyond, progressive "
          "refinement with rows on demand stores no matrix:", flush=True)
    free_rows = []
    for side in (QUICK_MATRIX_FREE_SIDES if quick else MATRIX_FREE_SIDES):
        row = in_fresh_process(_matrix_free, side, QUICK_SHOTS if quick else SHOTS)
        free_rows.append(row)
        print(f"{row['patches']:8d} patches: {row['shots']} progressive shots in "
              f"{row['progressive s']:.1f} s ({row['progressive s'] / row['shots'] * 1e3:.2f} ms "
              f"a shot; unshot power left {row['unshot after']:.2f}), memory peak rise "
              f"{row['progressive bytes'] / 2 ** 20:.0f} MiB (the matrix would take "
              f"{row['matrix would take'] / 2 ** 30:.1f} GiB)", flush=True)
    exponents["progressive shot time"] = fitted_exponent(
        [r["patches"] for r in free_rows], [r["progressive s"] / r["shots"] for r in free_rows])
    return {"stored": rows, "matrix free": free_rows, "exponents": exponents,
            "stored matrix fits up to": fits}


def readme_table(figures: dict, seconds: float) -> str:
    """The README's table of a full run (:mod:`prosim.bench.readme`): a row per size (time
    and memory of the hemicube, analytic, Jacobi and direct; blank where a size is past
    their limit), the fitted exponents in bold where time, and what fits and what shoots
    without a matrix."""
    columns = ("hemicube", "analytic", "jacobi", "direct")
    lines = [caption(f"`prosim bench scaling`: {minutes(seconds)} here, {os.cpu_count()} "
                     "cores, one run, each size in a process of its own; MiB is the rise of "
                     "the process's memory peak:"), "",
             "| patches | hemicube 32: s | MiB | analytic: s | MiB | jacobi to 1e-6: s | MiB "
             "| direct: s | MiB |", "|---|---|---|---|---|---|---|---|---|"]
    for row in figures["stored"]:
        cells = []
        for c in columns:
            s, b = row.get(f"{c} s"), row.get(f"{c} bytes")
            cells += ["", ""] if s is None else [f"{s:.3g}", thousands(round(b / 2 ** 20))]
        lines.append(f"| {thousands(row['patches'])} | " + " | ".join(cells) + " |")
    e = figures["exponents"]
    lines.append("| **fitted exponent** (time, memory) | " + " | ".join(
        f"**{e[c + ' time']:.2f}**, {e[c + ' memory']:.2f} |" for c in columns) + " |")
    steps = [r["jacobi steps"] for r in figures["stored"]]
    said = [f"Jacobi takes {min(steps)} steps at every size." if min(steps) == max(steps)
            else f"Jacobi takes {min(steps)} to {max(steps)} steps.",
            f"A matrix and the solver's copy fit up to about "
            f"{thousands(round(figures['stored matrix fits up to'], -3))} patches here."]
    free = [f"{r['progressive s']:.1f} s at {thousands(r['patches'])} patches "
            f"({r['progressive s'] / r['shots'] * 1e3:.1f} ms a shot, "
            f"{r['progressive bytes'] / 2 ** 20:.0f} MiB; the matrix would take "
            f"{r['matrix would take'] / 2 ** 30:.1f} GiB)" for r in figures["matrix free"]]
    if free:
        said.append(f"Without a matrix, progressive refinement shoots "
                    f"{thousands(figures['matrix free'][0]['shots'])} hemicube rows in "
                    + " and in ".join(free) + ".")
    return "\n".join(lines) + "\n\n" + caption(" ".join(said)) + "\n"
