"""``prosim bench solvers``: steps, time and memory to a relative residual of 1e-6.

For ``room`` and ``cornell_box`` at about 2 000 and 10 000 patches (form factors by the
hemicube at resolution 32, computed once per case and not counted), every solver; for
``progressive`` also when its unshot power fell to 10 %, 1 % and 0.1 % of the emitted.
Then ``progressive`` with no matrix at all on ``room`` at about 20 000 patches (hemicube rows
on demand, counted), to an unshot radiosity of 5 % of the emitted.
"""
from __future__ import annotations

import time
import tracemalloc

import numpy as np

CASES = {"room": (1.0, 0.14), "cornell_box": (0.04, 0.017)}
QUICK_CASES = {"room": (1.0,), "cornell_box": (0.04,)}
TOL = 1e-6
MATRIX_FREE = ("room", 0.09, 0.05)         # scene, max_edge (21 651 patches), tol
QUICK_MATRIX_FREE = ("room", 0.3, 0.2)


def bench_solvers(quick=False):
    from .. import form_factors, load_scene, make_patches
    from ..solvers import SOLVERS, solve

    cases = QUICK_CASES if quick else CASES
    print(f"prosim bench solvers: to relative residual {TOL:g}; form factors: hemicube 32")
    for scene_name, sizes in cases.items():
        scene = load_scene(scene_name)
        for h in sizes:
            patches = make_patches(scene, max_edge=h)
            start = time.perf_counter()
            F = form_factors(patches, "hemicube", resolution=32)
            print(f"\n{scene_name}: {patches.n} patches (max_edge {h}); form factors "
                  f"{time.perf_counter() - start:.1f} s, {F.matrix.nbytes / 2 ** 20:.0f} MiB")
            print(f"{'solver':14s} {'steps':>7s} {'seconds':>8s} {'extra MiB':>9s} "
                  f"{'residual':>9s}  notes")
            reference = None
            reciprocal = F.reciprocity_error() < 1e-9
            for name in ("direct", "cg", "gauss_seidel", "jacobi", "southwell", "progressive"):
                if name not in SOLVERS:
                    continue
                if name in ("gauss_seidel", "jacobi"):   # compile the jax kernel first
                    _warm_up(patches, F, name)
                tracemalloc.start()
                start = time.perf_counter()
                solution = solve(patches, F, name, tol=TOL, max_steps=10_000_000)
                seconds = time.perf_counter() - start
                peak = tracemalloc.get_traced_memory()[1]
                tracemalloc.stop()
                if reference is None:
                    reference = solution.radiosity
                error = np.abs(solution.radiosity - reference).max() / np.abs(reference).max()
                note = f"max diff to direct {error:.1e}"
                if name == "cg" and not reciprocal:
                    note += " (BiCGSTAB: the hemicube's factors are not reciprocal)"
                if name == "progressive":
                    if not reciprocal:
                        note += " (shooting uses F_ji = A_i F_ij / A_j: another system)"
                    unshot = solution.history["unshot"] / solution.history["unshot"][0]
                    t = solution.history["seconds"]
                    marks = [f"{p:g}: {t[np.argmax(unshot <= p)]:.2f} s" for p in (0.1, 0.01, 1e-3)
                             if (unshot <= p).any()]
                    note += "; unshot " + ", ".join(marks)
                print(f"{name:14s} {solution.steps:7d} {seconds:8.2f} {peak / 2 ** 20:9.1f} "
                      f"{solution.history['residual'][-1]:9.1e}  {note}", flush=True)
    _matrix_free(quick)


def _matrix_free(quick):
    """progressive refinement on a scene whose matrix would not fit: rows on demand."""
    import resource   # Unix only, as is the process-peak figure it gives

    from .. import load_scene, make_patches
    from ..formfactors import get_method
    from ..solvers import solve

    scene_name, h, tol = QUICK_MATRIX_FREE if quick else MATRIX_FREE
    patches = make_patches(load_scene(scene_name), max_edge=h)
    shots = 200
    print(f"\n{scene_name}: {patches.n} patches (max_edge {h}); no matrix (it would take "
          f"{patches.n ** 2 * 8 / 2 ** 30:.1f} GiB): progressive, {shots} shots a step, "
          f"hemicube 32 rows on demand, to tol {tol:g}")
    start = time.perf_counter()
    solution = solve(patches, None, "progressive", method=get_method("hemicube", resolution=32),
                     tol=tol, max_steps=10_000_000, shots_per_step=shots)
    seconds = time.perf_counter() - start
    # untraced (tracing numpy's allocations doubles the time): the whole process's peak
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    unshot = solution.history["unshot"] / solution.history["unshot"][0]
    t = solution.history["seconds"]
    marks = [f"{p:g}: {t[np.argmax(unshot <= p)]:.1f} s" for p in (0.5, 0.2, 0.1) if (unshot <= p).any()]
    print(f"  {solution.steps * shots} shots in {seconds:.1f} s "
          f"({seconds / (solution.steps * shots) * 1e3:.1f} ms a shot), process peak "
          f"{peak / 2 ** 20:.0f} MiB; unshot power {', '.join(marks)}; residual "
          f"{solution.history['residual'][-1]:.3f}")


def _warm_up(patches, F, name):
    from ..solvers.base import make_problem
    from ..solvers.kernels import device_arrays, gauss_seidel_step, jacobi_step
    problem = make_problem(patches, F)
    step = {"jacobi": jacobi_step, "gauss_seidel": gauss_seidel_step}[name]
    step(device_arrays(problem), problem.emission)
