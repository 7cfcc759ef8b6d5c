"""``prosim bench formfactors``: accuracy against cost for every method and knob setting.

Cases (issue 3): (a) two unit squares face to face, 0.1 .. 5 apart; (b) perpendicular unit
squares sharing an edge; (c) the inside of a unit cube, n x n patches per face; (d) the same
cube around a centred cube of side 0.5 (n/2 x n/2 per face), which blocks. Errors: (a), (b)
against Howell's closed forms; (c) ``analytic`` per entry against the rectilinear closed form
(on sampled pairs, every pair that shares an edge among them), the others per entry against
``analytic`` and per face against the closed forms; (d) per entry against a reference that
two quadratures of ``nishita``'s exact shadows agree on (printed); (c), (d) row sums.
"""
from __future__ import annotations

import time
import tracemalloc

import numpy as np

from ..formfactors import METHODS, get_method
from ..formfactors import closed_forms as cf
from ..materials import Material
from ..records import Patches
from ..testing import unit_cube


def bench_settings() -> list[tuple[str, dict]]:
    """(method, knobs) benchmarked, in order: every registered method at each of its
    ``bench_settings``."""
    return [(name, dict(knobs)) for name, cls in METHODS.items() for knobs in cls.bench_settings]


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
    patches = Patches.from_polygons([a, b], Material("grey", reflectance=(0.5,) * 3))
    start = time.perf_counter()
    value = method.row(patches, 0)[1]
    return value, time.perf_counter() - start


def closed_form_error(F, patches, samples=300, seed=0):
    """Max |F_ij - exact| over sampled pairs of a cube's patches on different faces (the
    closed form is exact there), always including pairs that share an edge."""
    rng = np.random.default_rng(seed)
    n = patches.n
    face = np.repeat(np.arange(6), n // 6)
    i, j = rng.integers(0, n, samples), rng.integers(0, n, samples)
    shared = np.array([(a, b) for a in range(0, n, max(1, n // 60)) for b in range(n)
                       if face[a] != face[b] and len(set(patches.corners[a]) & set(patches.corners[b])) == 2])
    if len(shared):
        i, j = np.concatenate([i, shared[:, 0]]), np.concatenate([j, shared[:, 1]])
    keep = face[i] != face[j]
    errors = [abs(F[a, b] - cf.rectilinear_polygons(patches.polygons([a])[0], patches.polygons([b])[0])
                  / patches.areas[a]) for a, b in zip(i[keep], j[keep])]
    return max(errors), int(keep.sum())


def blocked_reference(n, order=8):
    """(d)'s reference: nishita at a high order, its quadrature over the lower and the higher
    patch of each pair (the same exact shadows, kinks in other places); and their gap."""
    patches = unit_cube(n, inner=0.5)
    lower = get_method("nishita", order=order, side="lower").matrix(patches).matrix
    higher = get_method("nishita", order=order, side="higher").matrix(patches).matrix
    return 0.5 * (lower + higher), float(np.abs(lower - higher).max())


def bench_formfactors(quick=False) -> list[dict]:
    """Prints the figures; returns them, one dict per method setting and case."""
    records = []

    sizes = (2, 4, 8) if quick else (2, 4, 8, 16)
    print("prosim bench formfactors: errors against closed forms / analytic; time; peak memory")
    square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    references = {}
    blocked = {}
    for n in sizes[-2:]:
        start = time.perf_counter()
        blocked[n], gap = blocked_reference(n)
        print(f"(d) reference n={n:2d}: nishita order 8 over the lower / higher patch agree to "
              f"{gap:.1e} (max abs), {time.perf_counter() - start:.0f} s")
    for name, knobs in bench_settings():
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
        setting = {"method": name, "knobs": dict(knobs)}
        records.append({**setting, "case": "a", "error": max(errors),
                        "seconds": float(np.median(seconds))})
        wall = np.array([[0, 0, 0], [0, 1, 0], [0, 1, 1], [0, 0, 1]], float)
        value, t = _pair(method, square, wall)
        print(f"(b) perpendicular squares, shared edge: abs error "
              f"{abs(value - cf.perpendicular_rectangles(1, 1, 1)):.2e}, {t * 1e3:.1f} ms")
        records.append({**setting, "case": "b", "seconds": t,
                        "error": abs(value - cf.perpendicular_rectangles(1, 1, 1))})
        times = []
        for n in sizes:
            patches = unit_cube(n)
            F, t, peak = _measure(method, patches, memory=n <= 8)
            times.append(t)
            if name == "analytic" and not knobs:
                references[n] = F.matrix
            if name == "analytic":
                entry, checked = closed_form_error(F.matrix, patches)
            else:
                entry = np.abs(F.matrix - references[n]).max() if n in references else float("nan")
            face = np.repeat(np.arange(6), n * n)
            per_face = np.array([[F.matrix[face == a][:, face == b].sum() / (n * n)
                                  for b in range(6)] for a in range(6)])
            exact_face = np.where(np.eye(6, dtype=bool), 0.0, cf.perpendicular_rectangles(1, 1, 1))
            for a in range(6):
                exact_face[a, a ^ 1] = cf.parallel_rectangles(1, 1, 1)  # faces 2k, 2k+1 face each other
            entry_text = f"{entry:.1e}" + (f" ({checked} pairs, closed form)"
                                             if name == "analytic" else "")
            print(f"(c) cube n={n:2d} ({patches.n:4d} patches): {t:7.2f} s, "
                  f"{patches.n ** 2 / t:9.3g} entries/s, peak {peak / 2 ** 20:6.1f} MiB, "
                  f"face error {np.abs(per_face - exact_face).max():.1e}, entry error "
                  f"{entry_text}, row-sum error {np.abs(F.row_sums() - 1).max():.1e}")
            records.append({**setting, "case": "c", "n": n, "patches": patches.n,
                             "seconds": t, "peak bytes": peak, "entry error": float(entry),
                             "face error": float(np.abs(per_face - exact_face).max()),
                             "row-sum error": float(np.abs(F.row_sums() - 1).max())})
        if len(sizes) > 2:
            slope = np.polyfit(np.log(sizes[1:]), np.log(times[1:]), 1)[0]
            print(f"    time ~ n^{slope:.2f} (patches^{slope / 2:.2f})")
        for n in sizes[-2:]:
            patches = unit_cube(n, inner=0.5)
            F, t, peak = _measure(method, patches, memory=n <= 8)
            note = "" if method.handles_occlusion else " (ignores occlusion)"
            print(f"(d) cube around a cube n={n:2d} ({patches.n:4d} patches): {t:7.2f} s, "
                  f"peak {peak / 2 ** 20:6.1f} MiB, entry error "
                  f"{np.abs(F.matrix - blocked[n]).max():.1e}, row-sum error "
                  f"{np.abs(F.row_sums() - 1).max():.1e}{note}")
            records.append({**setting, "case": "d", "n": n, "patches": patches.n,
                            "seconds": t, "peak bytes": peak,
                            "entry error": float(np.abs(F.matrix - blocked[n]).max()),
                            "row-sum error": float(np.abs(F.row_sums() - 1).max())})
    return records
