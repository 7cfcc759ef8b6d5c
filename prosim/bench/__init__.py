"""Benchmarks: they print figures (medians over repeats); tests never assert a time."""
from __future__ import annotations

import os
import platform
import statistics
import time


def _median_time(function, repeats):
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def bench_scenes(quick=False):
    """Per scene: CSG (load + booleans) and meshing time, patch counts at two patch sizes."""
    from .. import load_scene, make_patches
    from ..patches import default_max_edge
    from ..scene.loader import available_scenes

    repeats = 1 if quick or os.environ.get("PROSIM_QUICK") == "1" else 3
    print(f"prosim bench scenes: median of {repeats} runs; {os.cpu_count()} cores, "
          f"Python {platform.python_version()}")
    print(f"{'scene':18s} {'csg s':>7s} {'h1':>7s} {'patches':>8s} {'mesh s':>7s} "
          f"{'h2':>7s} {'patches':>8s} {'mesh s':>7s} {'min angle':>9s} {'max aspect':>10s}")
    for name in available_scenes():
        csg, scene = _median_time(lambda: load_scene(name), repeats)
        h1 = default_max_edge(scene)
        h2 = 0.1 if name.startswith("room") else h1 / 2
        row = [f"{name:18s} {csg:7.2f}"]
        for h in (h1, h2):
            t, patches = _median_time(lambda: make_patches(scene, max_edge=h), repeats)
            row.append(f"{h:7.3f} {patches.n:8d} {t:7.2f}")
        q = patches.quality()
        row.append(f"{q['min_triangle_angle']:9.1f} {q['max_quad_aspect']:10.2f}")
        print(" ".join(row), flush=True)


def run(what: str, quick: bool = False):
    from .adaptive import bench_adaptive
    from .formfactors import bench_formfactors
    from .solvers import bench_solvers
    {"scenes": bench_scenes, "formfactors": bench_formfactors,
     "solvers": bench_solvers, "adaptive": bench_adaptive}[what](quick=quick)
