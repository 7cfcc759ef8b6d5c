"""``prosim bench solvers``: steps, time and memory to a relative residual of 1e-6.

For ``room`` and ``cornell_box`` at about 2 000 and 10 000 patches (form factors by the
hemicube at resolution 32, computed once per case and not counted), every solver; for
``progressive`` (100 shots a step) also when its unshot power fell to 10 %, 1 % and 0.1 % of
the emitted; and what ``solver="auto"`` picks. Then ``progressive`` with no matrix at all on
``room`` at about 20 000 patches (hemicube rows on demand, counted), to an unshot radiosity of
5 % of the emitted.

Memory is the process's resident size at its peak during the solve, above what it was
before: numpy's arrays and jax's device buffers (on a CPU they are host memory) alike. Each
part runs in a process of its own whose allocator returns freed blocks (see ``_in_child``).
"""
from __future__ import annotations

import os
import threading
import time

import numpy as np

CASES = {"room": (1.0, 0.14), "cornell_box": (0.04, 0.017)}
QUICK_CASES = {"room": (1.0,), "cornell_box": (0.04,)}
TOL = 1e-6
SHOTS = 100                                # progressive: shots a recorded step
MATRIX_FREE = ("room", 0.09, 0.05)         # scene, max_edge (21 651 patches), tol
QUICK_MATRIX_FREE = ("room", 0.3, 0.2)
ORDER = ("direct", "cg", "gauss_seidel", "jacobi", "southwell", "progressive")


class PeakMemory:
    """Resident memory at its peak while the block runs, above what it was at the start
    (sampled every 2 ms: allocations shorter than that can be missed)."""

    def __enter__(self):
        import psutil
        self._process = psutil.Process()
        self.start = self.peak = self._process.memory_info().rss
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._sample, daemon=True)
        self._thread.start()
        return self

    def _sample(self):
        while not self._stop.wait(0.002):
            self.peak = max(self.peak, self._process.memory_info().rss)

    def __exit__(self, *exc):
        self._stop.set()
        self._thread.join()
        self.peak = max(self.peak, self._process.memory_info().rss)

    @property
    def extra_mib(self) -> float:
        return (self.peak - self.start) / 2 ** 20


def bench_solvers(quick=False):
    quick = quick or os.environ.get("PROSIM_QUICK") == "1"
    _in_child(_table, quick)
    _in_child(_matrix_free, quick)


def _in_child(target, *args):
    """Run ``target(*args)`` in a fresh process whose C allocator hands every large block back
    to the system when it is freed (a fixed mmap threshold), so resident memory is live memory
    and each run's peak is its own."""
    import multiprocessing

    # 4 MiB: n x n matrices above it, the (n, 3) temporaries of a step below (mapping those
    # anew at every step would slow the kernels)
    os.environ.setdefault("MALLOC_MMAP_THRESHOLD_", str(1 << 22))
    child = multiprocessing.get_context("spawn").Process(target=target, args=args)
    child.start()
    child.join()
    if child.exitcode:
        raise RuntimeError(f"benchmark {target.__name__} failed (exit code {child.exitcode})")


def _table(quick):
    from .. import form_factors, load_scene, make_patches
    from ..solvers import SOLVERS, choose, solve
    from ..solvers.base import make_problem

    cases = QUICK_CASES if quick else CASES
    print(f"prosim bench solvers: to relative residual {TOL:g}; form factors: hemicube 32; "
          f"{os.cpu_count()} cores")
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
            for name in (n for n in ORDER if n in SOLVERS):
                knobs = {"shots_per_step": SHOTS} if name == "progressive" else {}
                _warm_up(patches, F, name, knobs)
                with PeakMemory() as memory:
                    start = time.perf_counter()
                    solution = solve(patches, F, name, tol=TOL, max_steps=10_000_000, **knobs)
                    seconds = time.perf_counter() - start
                if reference is None:
                    reference = solution.radiosity
                error = np.abs(solution.radiosity - reference).max() / np.abs(reference).max()
                print(f"{name:14s} {solution.steps:7d} {seconds:8.2f} {memory.extra_mib:9.0f} "
                      f"{solution.history['residual'][-1]:9.1e}  "
                      f"{_notes(name, solution, error, reciprocal)}", flush=True)
            picked, _, why = choose(make_problem(patches, F))
            print(f"auto picks {picked}: {why}")


def _notes(name, solution, error, reciprocal):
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
    return note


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
          f"hemicube 32 rows on demand, to tol {tol:g}", flush=True)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    start = time.perf_counter()
    solution = solve(patches, None, "progressive", method=get_method("hemicube", resolution=32),
                     tol=tol, max_steps=10_000_000, shots_per_step=shots)
    seconds = time.perf_counter() - start
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    unshot = solution.history["unshot"] / solution.history["unshot"][0]
    t = solution.history["seconds"]
    marks = [f"{p:g}: {t[np.argmax(unshot <= p)]:.1f} s" for p in (0.5, 0.2, 0.1) if (unshot <= p).any()]
    print(f"  {solution.steps * shots} shots in {seconds:.1f} s "
          f"({seconds / (solution.steps * shots) * 1e3:.1f} ms a shot), process peak "
          f"{peak / 2 ** 20:.0f} MiB ({before / 2 ** 20:.0f} MiB before the solve, with the "
          f"patches and the libraries); unshot power {', '.join(marks)}; residual "
          f"{solution.history['residual'][-1]:.3f}", flush=True)


def _warm_up(patches, F, name, knobs):
    """Compile the solver's jax kernels on this size before timing it (a short solve)."""
    from ..solvers import get_solver
    from ..solvers.base import make_problem
    if name != "direct":
        problem, solver = make_problem(patches, F), get_solver(name, **knobs)
        state = solver.step(problem, solver.init(problem))
        # free its device copy of F now (jax frees buffers asynchronously otherwise, and the
        # solve timed next would reuse the memory and show no copy)
        for array in state.get("device", {}).get("arrays", {}).values():
            array.delete()
