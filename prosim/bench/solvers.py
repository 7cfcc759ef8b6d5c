"""``prosim bench solvers``: steps, time and memory to a relative residual of 1e-6.

For ``room`` and ``cornell_box`` at about 2 000 and 10 000 patches (form factors by the
hemicube at resolution 32, computed once per case and not counted), every solver; for
``progressive`` (100 shots a step) also when its unshot power fell to 10 %, 1 % and 0.1 % of
the emitted; and what ``solver="auto"`` picks. Then ``progressive`` with no matrix at all on
``room`` at about 20 000 patches (hemicube rows on demand, counted), to an unshot radiosity of
5 % of the emitted.

Memory ("extra MiB") is what the solve (with its compilation) added to the high-water mark of
resident memory of a process that holds only the case's patches and matrix: numpy's arrays
and jax's device buffers (on a CPU they are host memory) alike. Each solver runs in a process
of its own (see :func:`prosim.memory.in_fresh_process`).
"""
from __future__ import annotations

import os
import time

import numpy as np

from ..formfactors import form_factors, get_method
from ..memory import in_fresh_process, measured, peak, reset_peak
from ..patches import make_patches
from ..quick import quick as quick_mode
from ..records import FormFactors, Solution
from ..scene.loader import load_scene
from ..solvers import SOLVERS, choose, get_solver, solve
from ..solvers.base import make_problem
from .readme import caption, minutes, scientific, thousands

CASES = {"room": (1.0, 0.14), "cornell_box": (0.04, 0.017)}
QUICK_CASES = {"room": (1.0,), "cornell_box": (0.04,)}
TOL = 1e-6
SHOTS = 100                                # progressive: shots a recorded step
UNSHOT = (0.1, 0.01, 1e-3)                 # progressive: seconds to these unshot shares
MATRIX_FREE = ("room", 0.09, 0.05)         # scene, max_edge (21 651 patches), tol
QUICK_MATRIX_FREE = ("room", 0.3, 0.2)
ORDER = ("direct", "cg", "gauss_seidel", "jacobi", "southwell", "progressive")
HEADINGS = {"cg": "cg (BiCGSTAB)", "progressive": f"progressive ({SHOTS} shots a step)"}


def bench_solvers(quick=False) -> dict:
    """Prints the figures; returns them: ``stored`` (a dict per case and solver) and
    ``matrix free``."""
    quick = quick or quick_mode()
    return {"stored": _table(quick), "matrix free": in_fresh_process(_matrix_free, quick)}


def _table(quick):
    import tempfile

    cases = QUICK_CASES if quick else CASES
    records = []
    print(f"prosim bench solvers: to relative residual {TOL:g}; form factors: hemicube 32; "
          f"{os.cpu_count()} cores; each solver in a process of its own")
    with tempfile.TemporaryDirectory() as folder:
        for scene_name, sizes in cases.items():
            scene = load_scene(scene_name)
            for h in sizes:
                patches = make_patches(scene, max_edge=h)
                start = time.perf_counter()
                F = form_factors(patches, "hemicube", resolution=32)
                print(f"\n{scene_name}: {patches.n} patches (max_edge {h}); form factors "
                      f"{time.perf_counter() - start:.1f} s, {F.matrix.nbytes / 2 ** 20:.0f} MiB")
                print(f"{'solver':14s} {'steps':>7s} {'seconds':>8s} {'extra MiB':>9s} "
                      f"{'residual':>9s}  notes", flush=True)
                case = os.path.join(folder, "case")
                np.save(case + ".npy", F.matrix)
                Solution(patches.emission, patches.areas, "none", patches=patches).save(case + ".npz")
                reference = None
                reciprocal = F.reciprocity_error() < 1e-9
                for name in (n for n in ORDER if n in SOLVERS):
                    knobs = {"shots_per_step": SHOTS} if name == "progressive" else {}
                    solution, seconds, extra = in_fresh_process(_one_solver, case, name, knobs)
                    if reference is None:
                        reference = solution.radiosity
                    error = np.abs(solution.radiosity - reference).max() / np.abs(reference).max()
                    print(f"{name:14s} {solution.steps:7d} {seconds:8.2f} {extra / 2 ** 20:9.0f} "
                          f"{solution.history['residual'][-1]:9.1e}  "
                          f"{_notes(name, solution, error, reciprocal)}", flush=True)
                    records.append({"scene": scene_name, "patches": patches.n, "solver": name,
                                    "steps": solution.steps, "seconds": seconds,
                                    "extra bytes": extra, "max difference to direct": error,
                                    "residual": float(solution.history["residual"][-1]),
                                    **({f"unshot {p:g} seconds": t for p, t in
                                        _unshot_seconds(solution, UNSHOT).items()}
                                       if name == "progressive" else {})})
                picked, _, why = choose(make_problem(patches, F))
                print(f"auto picks {picked}: {why}")
    return records


def _one_solver(case, name, knobs):
    """Load a case's patches and matrix, compile the solver (a first step), then time a solve.
    Returns (solution without its patches, seconds, bytes the solve added to what the process
    held before it, at its peak)."""
    import dataclasses
    import gc

    patches = Solution.load(case + ".npz").patches
    F = FormFactors(np.load(case + ".npy"), patches.areas, "hemicube")
    if name != "direct":      # compile its jax kernels on this size first (not counted)
        problem, solver = make_problem(patches, F), get_solver(name, **knobs)
        state = solver.step(problem, solver.init(problem))
        for array in state.get("device", {}).get("arrays", {}).values():
            array.delete()    # now: jax would free its copy of F later, inside the solve
        del problem, solver, state
    gc.collect()
    solution, seconds, extra = measured(
        lambda: solve(patches, F, name, tol=TOL, max_steps=10_000_000, **knobs))
    return dataclasses.replace(solution, patches=None), seconds, extra


def _unshot_seconds(solution, levels) -> dict[float, float]:
    """Progressive refinement's seconds until its unshot power fell to each of ``levels``
    (shares of the emitted), for those it reached: {level: seconds}."""
    unshot = solution.history["unshot"] / solution.history["unshot"][0]
    t = solution.history["seconds"]
    return {p: float(t[np.argmax(unshot <= p)]) for p in levels if (unshot <= p).any()}


def _notes(name, solution, error, reciprocal):
    note = f"max diff to direct {error:.1e}"
    if name == "cg" and not reciprocal:
        note += " (BiCGSTAB: the hemicube's factors are not reciprocal)"
    if name == "progressive":    # it shoots the matrix's columns: F's own system, as direct
        marks = [f"{p:g}: {t:.2f} s" for p, t in _unshot_seconds(solution, UNSHOT).items()]
        note += "; unshot " + ", ".join(marks)
    return note


def _matrix_free(quick):
    """progressive refinement on a scene whose matrix would not fit: rows on demand."""
    scene_name, h, tol = QUICK_MATRIX_FREE if quick else MATRIX_FREE
    patches = make_patches(load_scene(scene_name), max_edge=h)
    shots = 200
    print(f"\n{scene_name}: {patches.n} patches (max_edge {h}); no matrix (it would take "
          f"{patches.n ** 2 * 8 / 2 ** 30:.1f} GiB): progressive, {shots} shots a step, "
          f"hemicube 32 rows on demand, to tol {tol:g}", flush=True)
    before = reset_peak()
    start = time.perf_counter()
    solution = solve(patches, None, "progressive", method=get_method("hemicube", resolution=32),
                     tol=tol, max_steps=10_000_000, shots_per_step=shots)
    seconds = time.perf_counter() - start
    highest = peak()
    marks = [f"{p:g}: {t:.1f} s" for p, t in _unshot_seconds(solution, (0.5, 0.2, 0.1)).items()]
    print(f"  {solution.steps * shots} shots in {seconds:.1f} s "
          f"({seconds / (solution.steps * shots) * 1e3:.1f} ms a shot), process peak "
          f"{highest / 2 ** 20:.0f} MiB ({before / 2 ** 20:.0f} MiB before the solve, with the "
          f"patches and the libraries); unshot power {', '.join(marks)}; residual "
          f"{solution.history['residual'][-1]:.3f}", flush=True)
    return {"scene": scene_name, "patches": patches.n, "shots": solution.steps * shots,
            "seconds": seconds, "peak bytes": highest, "tol": tol}


def readme_table(figures: dict, seconds: float) -> str:
    """The README's table of a full run (:mod:`prosim.bench.readme`): a row per case, a
    column per solver: seconds and steps (direct: its memory; progressive: its shots),
    the fastest in bold."""
    records = figures["stored"]
    cases = list(dict.fromkeys((r["scene"], r["patches"]) for r in records))
    lines = [caption(f"`prosim bench solvers`: {minutes(seconds)} here, {os.cpu_count()} "
                     "cores; hemicube 32 factors; to a relative residual of "
                     f"{scientific(TOL, 0)}; each solver in a process of its own; MiB is what "
                     "the solve adds to the process's memory peak:"), "",
             "| case | " + " | ".join(HEADINGS.get(n, n) for n in ORDER) + " |",
             "|---|" + "---|" * len(ORDER)]
    for k, (scene, n) in enumerate(cases):
        row = {r["solver"]: r for r in records if (r["scene"], r["patches"]) == (scene, n)}
        fastest = min(row.values(), key=lambda r: r["seconds"])["solver"]
        cells = []
        for name in ORDER:
            r = row[name]
            time_ = f"{r['seconds']:.3g} s"
            time_ = f"**{time_}**" if name == fastest else time_
            if name == "direct":
                what = f"{thousands(round(r['extra bytes'] / 2 ** 20))} MiB"
            elif name == "progressive":
                what = f"{thousands(r['steps'] * SHOTS)}" + (" shots" if k == 0 else "")
            else:
                what = f"{r['steps']}" + (" steps" if k == 0 and name == "cg" else "")
            cells.append(f"{time_}, {what}")
        label = f"{scene}, {thousands(n)}" + (" patches" if k == 0 else "")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    first = next(r for r in records if r["solver"] == "progressive")
    lines += ["", caption(
        f"Progressive refinement has the image at 10 % unshot power after "
        f"{first['unshot 0.1 seconds']:.2g} s at {thousands(first['patches'])} patches "
        f"({first['scene']}).")]
    free = figures["matrix free"]
    if free:
        lines += ["", caption(
            f"With no matrix at all, `progressive` runs `{free['scene']}` at "
            f"{thousands(free['patches'])} patches (the matrix would take "
            f"{free['patches'] ** 2 * 8 / 2 ** 30:.1f} GiB): hemicube rows on demand, "
            f"{thousands(free['shots'])} shots ({free['seconds'] / free['shots'] * 1e3:.1f} ms "
            f"each) to an unshot radiosity of {free['tol'] * 100:g} % in {free['seconds']:.0f} s, "
            f"the process peaking at {free['peak bytes'] / 2 ** 20:.0f} MiB.")]
    return "\n".join(lines) + "\n"
