"""``prosim bench formfactors``: accuracy against cost for every method and knob setting.

Cases (issue 3): (a) two unit squares face to face, 0.1 .. 5 apart; (b) perpendicular unit
squares sharing an edge; (c) the inside of a unit cube, n x n patches per face; (d) the same
cube around a centred cube of side 0.5 (n/2 x n/2 per face), which blocks. Errors: (a), (b)
against Howell's closed forms; (c) per entry against ``analytic`` (exact there, unoccluded
and convex) and per face against the closed forms; (c), (d) row sums against 1.
"""
from __future__ import annotations

import time
import tracemalloc

import numpy as np

from ..testing import unit_cube

# knob settings benchmarked per method (the registry decides which methods exist)
SETTINGS = {
    "analytic": [{}],
    "hemicube": [{"resolution": 32}, {"resolution": 64}, {"resolution": 64, "sample_order": 2}],
    "hybrid": [{"resolution": 64}, {"resolution": 64, "sample_order": 2}],
    "nusselt": [{"points": 1, "rays": 1024}, {"points": 4, "rays": 1024}],
    "raycast": [{"samples": 4}, {"samples": 16}],
}


def _measure(method, patches, memory=True):
    """(FormFactors, seconds, peak bytes or nan): timed without tracing (tracemalloc slows
    numpy's allocations), then traced once more for the memory when ``memory``."""
    start = time.perf_counter()
    F = method.matrix(patches)
    seconds = time.perf_counter() - start
    peak = float("nan")
    if memory:
        tracemalloc.start()
        method.matrix(patches)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    return F, seconds, peak


def _pair(method, a, b):
    from ..materials import Material
    from ..records import Patches

    patches = Patches.from_polygons([a, b], Material("grey", reflectance=(0.5,) * 3))
    start = time.perf_counter()
    value = method.row(patches, 0)[1]
    return value, time.perf_counter() - start


def bench_formfactors(quick=False):
    from ..formfactors import METHODS, get_method
    from ..formfactors import closed_forms as cf

    sizes = (2, 4, 8) if quick else (2, 4, 8, 16)
    print("prosim bench formfactors: errors against closed forms / analytic; time; peak memory")
    square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    references = {}
    for name in METHODS:
        for knobs in SETTINGS.get(name, [{}]):
            method = get_method(name, **knobs)
            label = f"{name} {knobs or ''}".strip()
            print(f"\n== {label}")
            errors, seconds = [], []
            for gap in (0.1, 0.5, 1.0, 2.0, 5.0):
                upper = np.array([[0, 0, gap], [0, 1, gap], [1, 1, gap], [1, 0, gap]], float)
                value, t = _pair(method, square, upper)
                errors.append(abs(value - cf.parallel_rectangles(1, 1, gap)))
                seconds.append(t)
            print(f"(a) facing squares 0.1..5 apart: max abs error {max(errors):.2e}, "
                  f"median {np.median(seconds) * 1e3:.1f} ms per pair")
            wall = np.array([[0, 0, 0], [0, 1, 0], [0, 1, 1], [0, 0, 1]], float)
            value, t = _pair(method, square, wall)
            print(f"(b) perpendicular squares, shared edge: abs error "
                  f"{abs(value - cf.perpendicular_rectangles(1, 1, 1)):.2e}, {t * 1e3:.1f} ms")
            times = []
            for n in sizes:
                patches = unit_cube(n)
                F, t, peak = _measure(method, patches, memory=n <= 8)
                times.append(t)
                if name == "analytic":
                    references[n] = F.matrix
                entry = (np.abs(F.matrix - references[n]).max()
                         if n in references and name != "analytic" else float("nan"))
                face = np.repeat(np.arange(6), n * n)
                per_face = np.array([[F.matrix[face == a][:, face == b].sum() / (n * n)
                                      for b in range(6)] for a in range(6)])
                exact_face = np.where(np.eye(6, dtype=bool), 0.0, cf.perpendicular_rectangles(1, 1, 1))
                for a in range(6):
                    exact_face[a, a ^ 1] = cf.parallel_rectangles(1, 1, 1)  # faces 2k, 2k+1 face each other
                entry_text = "reference" if name == "analytic" else f"{entry:.1e}"
                print(f"(c) cube n={n:2d} ({patches.n:4d} patches): {t:7.2f} s, "
                      f"{patches.n ** 2 / t:9.3g} entries/s, peak {peak / 2 ** 20:6.1f} MiB, "
                      f"face error {np.abs(per_face - exact_face).max():.1e}, entry error "
                      f"{entry_text}, row-sum error {np.abs(F.row_sums() - 1).max():.1e}")
            if len(sizes) > 2:
                slope = np.polyfit(np.log(sizes[1:]), np.log(times[1:]), 1)[0]
                print(f"    time ~ n^{slope:.2f} (patches^{slope / 2:.2f})")
            for n in sizes[-2:]:
                patches = unit_cube(n, inner=0.5)
                F, t, peak = _measure(method, patches, memory=n <= 8)
                note = "" if method.handles_occlusion else " (ignores occlusion)"
                print(f"(d) cube around a cube n={n:2d} ({patches.n:4d} patches): {t:7.2f} s, "
                      f"peak {peak / 2 ** 20:6.1f} MiB, row-sum error "
                      f"{np.abs(F.row_sums() - 1).max():.1e}{note}")
