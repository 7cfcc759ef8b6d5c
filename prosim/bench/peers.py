"""``prosim bench peers``: pyviewfactor beside PROSIM's methods, on the same cases, in one run.

pyviewfactor (Mouvet et al., PyPI; ``pip install -e ".[peers]"``) integrates each pair with
its semi-analytic SA-30 kernel and decides occlusion all or nothing per pair, by one ray
between the centroids (``obstacles``; here the scene itself). Its matrix is F[i, j] =
F(j -> i): we transpose it. Cases, errors as in ``prosim bench formfactors``:

- (a) facing unit squares 1 apart, (b) perpendicular unit squares sharing an edge: against
  Howell's closed forms;
- (c) the inside of the unit cube, n x n patches a face: entries against the rectilinear
  closed form on sampled pairs (every pair sharing an edge among them), and row sums;
- (d) the cube around a cube: entries against the reference that two quadratures of
  ``nishita``'s exact shadows agree on, and row sums.

pyviewfactor compiles its kernels (numba) on first use: that is timed apart, on a pair and
a small occluded cube.
"""
from __future__ import annotations

import os
import time

import numpy as np

from ..errors import ProsimError
from ..formfactors import closed_forms as cf
from ..formfactors import get_method
from ..materials import Material
from ..quick import quick as quick_mode
from ..records import Patches
from ..testing import unit_cube
from .formfactors import blocked_reference, closed_form_error
from .readme import caption, minutes, scientific, thousands

OURS = {"analytic": {}, "nishita": {"order": 2, "side": "row", "tol": 1e-7},
        "hemicube": {"resolution": 64}}
SIZES, QUICK_SIZES = (4, 8, 16), (4, 8)


def _pyviewfactor():
    try:
        import pyviewfactor
    except ImportError as exc:
        raise ProsimError("prosim bench peers needs pyviewfactor, an optional extra: "
                          "pip install -e \".[peers]\"") from exc
    return pyviewfactor


def pyviewfactor_matrix(patches, occlusion: bool):
    """(n, n) F_ij of ``patches`` by pyviewfactor, and its seconds."""
    pvf = _pyviewfactor()
    mesh = patches.to_pyvista()
    start = time.perf_counter()
    F = pvf.compute_viewfactor_matrix(mesh, obstacles=[mesh] if occlusion else None)
    return np.ascontiguousarray(F.T), time.perf_counter() - start


def bench_peers(quick=False) -> list[dict]:
    """Prints the side-by-side table; returns a dict per (tool, case)."""
    pvf = _pyviewfactor()
    quick = quick or quick_mode()
    sizes = QUICK_SIZES if quick else SIZES
    grey = Material("grey", reflectance=(0.5,) * 3)
    square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    pairs = {"a": (Patches.from_polygons([square, square[::-1] + (0, 0, 1)], grey),
                   cf.parallel_rectangles(1, 1, 1)),
             "b": (Patches.from_polygons([square, np.array([[0, 1, 0], [0, 1, 1], [0, 0, 1],
                                                            [0, 0, 0]], float)], grey),
                   cf.perpendicular_rectangles(1, 1, 1))}
    start = time.perf_counter()
    pyviewfactor_matrix(pairs["a"][0], occlusion=False)
    pyviewfactor_matrix(unit_cube(2, inner=0.5), occlusion=True)
    compile_seconds = time.perf_counter() - start
    print(f"prosim bench peers: pyviewfactor {pvf.__version__} (numba compile on first use: "
          f"{compile_seconds:.1f} s, not counted) beside PROSIM; "
          f"{os.cpu_count()} cores", flush=True)
    tools = {"pyviewfactor": None}
    for m, k in OURS.items():
        tools[f"prosim {m} {','.join(f'{a}={b}' for a, b in k.items())}".strip()] = \
            get_method(m, **k)
    blocked = {n: blocked_reference(n)[0] for n in sizes}
    records = []

    def measure(tool, method, patches, occlusion):
        if method is None:
            return pyviewfactor_matrix(patches, occlusion)
        F = method.matrix(patches)
        return F.matrix, F.cost["seconds"]

    print(f"{'tool':40s} {'case':22s} {'seconds':>8s} {'entry error':>11s} {'row-sum error':>13s}")
    for tool, method in tools.items():
        for case, (patches, exact) in pairs.items():
            F, seconds = measure(tool, method, patches, False)
            records.append({"tool": tool, "case": case, "seconds": seconds,
                            "entry error": abs(F[0, 1] - exact),
                            **({"compile seconds": compile_seconds} if method is None else {})})
            print(f"{tool:40s} {'(' + case + ') a pair':22s} {seconds:8.3f} "
                  f"{records[-1]['entry error']:11.1e}", flush=True)
        for n in sizes:
            for case, patches in (("c", unit_cube(n)), ("d", unit_cube(n, inner=0.5))):
                if case == "d" and method is not None and not method.handles_occlusion:
                    continue
                F, seconds = measure(tool, method, patches, case == "d")
                entry = closed_form_error(F, patches)[0] if case == "c" else \
                    float(np.abs(F - blocked[n]).max())
                rows = float(np.abs(F.sum(axis=1) - 1).max())
                records.append({"tool": tool, "case": case, "n": n, "patches": patches.n,
                                "seconds": seconds, "entry error": entry, "row-sum error": rows})
                print(f"{tool:40s} {f'({case}) n={n} ({patches.n} patches)':22s} {seconds:8.3f} "
                      f"{entry:11.1e} {rows:13.1e}", flush=True)
    return records


LABELS = {"pyviewfactor": None, "prosim analytic": "`analytic`",
          "prosim nishita order=2,side=row,tol=1e-07": '`nishita` order 2, `side="row"`',
          "prosim hemicube resolution=64": "`hemicube` 64"}


def readme_table(records: list[dict], seconds: float) -> str:
    """The README's table of a full run (:mod:`prosim.bench.readme`): a row per tool, the
    largest cube of cases (c) and (d): seconds, largest entry error, largest row-sum error."""
    pvf = _pyviewfactor()
    n = max(r["n"] for r in records if "n" in r)
    patches = {case: next(r["patches"] for r in records if r.get("n") == n and r["case"] == case)
               for case in "cd"}
    lines = [f"| tool | (c) cube, n = {n}: s | entry error | row sums | (d) cube around a cube, "
             f"n = {n}: s | entry error | row sums |", "|---|---|---|---|---|---|---|"]
    for tool in dict.fromkeys(r["tool"] for r in records):
        label = LABELS.get(tool, tool) or f"pyviewfactor {pvf.__version__}"
        cells = []
        for case in "cd":
            r = next((r for r in records if r["tool"] == tool and r["case"] == case
                      and r["n"] == n), None)
            cells += (["(ignores occlusion)", "", ""] if r is None and case == "d" else
                      [f"{r['seconds']:.3g}", scientific(r["entry error"]),
                       scientific(r["row-sum error"])])
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    compile_seconds = next(r["compile seconds"] for r in records if "compile seconds" in r)
    return (caption(f"`prosim bench peers`: {minutes(seconds)} here, {os.cpu_count()} cores, "
                    f"one run; {thousands(patches['c'])} and {thousands(patches['d'])} patches; "
                    "pyviewfactor's "
                    f"numba kernels compiled first ({compile_seconds:.1f} s, not counted):")
            + "\n\n" + "\n".join(lines) + "\n")
