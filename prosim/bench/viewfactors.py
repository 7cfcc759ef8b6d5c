"""``prosim bench viewfactors``: view factors between meshes, against closed forms and
pyviewfactor, in one run.

Cases in the manner of OpenViewFactor's verification suite, each at growing mesh sizes:
parallel unit plates a unit apart and perpendicular ones sharing an edge (Howell C-11 and
C-14), coaxial discs of radii 1 and 0.5 at 0.8 (their 96-gons' own contour integral, taken
whole, is the reference: the meshes are those polygons exactly), coaxial cylinders of
radii 0.5 and 1 and length 1 as 96-sided prisms, from the inner one's outside to the outer
one's inside (the reference: the prisms' 96 facets each taken whole, exactly; they are
within 7.4e-5 of the smooth cylinders' closed form,
:func:`prosim.formfactors.closed_forms.coaxial_cylinders`), a sphere of radius 0.5 inside a
concentric one of radius 1 (a convex body sees only its enclosure: F = 1, whatever the
faceting), and a blocked pair: the parallel plates with an opaque square of side sqrt(0.2)
midway between them (:func:`prosim.formfactors.closed_forms.squares_shaded_midway`; a side
of no simple ratio, so that no ray between the meshes' regular points grazes its edge).
PROSIM's :func:`prosim.formfactors.view_factor` takes its default ``method="auto"``, which
beyond ``SURFACE_PAIRS`` pairs integrates the near pairs exactly and the far ones by Gauss
and centroid rules, with shadow rays where there are obstacles
(:mod:`prosim.formfactors.surfaces`); below it, ``analytic`` (``nishita`` with obstacles).
pyviewfactor (``pip install -e ".[peers]"``), where installed, computes the same pairs
(its matrix over both meshes, so four times the pairs between them) on the smaller
sizes, without obstacles (its matrix has none to give).

Printed per case and size: triangles per surface, the factor, its error against the
reference, seconds (median of ``REPEATS``), and pyviewfactor's factor, error and seconds.
"""
from __future__ import annotations

import statistics
import time

import numpy as np

from ..formfactors import closed_forms as cf
from ..formfactors import view_factor
from ..formfactors.polygons import polygon_to_polygon
from ..materials import Material
from ..quick import quick as quick_mode
from ..records import Patches
from .readme import caption, minutes, scientific, thousands

PLATES, QUICK_PLATES = (10, 24, 40, 71), (10, 24)      # squares a side: 2 n^2 triangles
RINGS, QUICK_RINGS = (4, 8, 16), (4,)                  # rings of each 96-gon disc
SPHERES, QUICK_SPHERES = (2, 3, 4), (2,)               # icosphere subdivisions
ROWS, QUICK_ROWS = (4, 26, 52), (4,)                   # rows along each cylinder facet
SIDES = 96                                             # of the prisms (cylinders, discs)
SHADE = 0.2 ** 0.5                                     # side of the midway square
PEER_LIMIT = 1_200             # triangles per surface pyviewfactor is run up to
REPEATS = 3
TIMED_ONCE_ABOVE = 5000                 # triangles a surface: larger cases are timed once
GREY = Material("grey", reflectance=0.5)
REFERENCES = {"parallel plates": "C-11", "perpendicular plates": "C-14",       # README's
              "coaxial discs": "96-gons", "coaxial cylinders": "96-sided prisms",
              "sphere in sphere": "F = 1"}


def plate(n: int, frame) -> list[np.ndarray]:
    """The unit square cut into n x n squares of two triangles, mapped by frame(u, v)."""
    g = np.linspace(0, 1, n + 1)
    out = []
    for a in range(n):
        for b in range(n):
            p = [frame(g[a], g[b]), frame(g[a + 1], g[b]), frame(g[a + 1], g[b + 1]),
                 frame(g[a], g[b + 1])]
            out += [np.array([p[0], p[1], p[2]], float), np.array([p[0], p[2], p[3]], float)]
    return out


def disc(polygon: np.ndarray, rings: int) -> list[np.ndarray]:
    """A convex polygon as ``rings`` rings of triangles about its centroid."""
    centre = polygon.mean(axis=0)
    k = len(polygon)
    out = []
    steps = np.linspace(0, 1, rings + 1)
    for t0, t1 in zip(steps[:-1], steps[1:]):
        inner, outer = centre + t0 * (polygon - centre), centre + t1 * (polygon - centre)
        for s in range(k):
            q = [inner[s], outer[s], outer[(s + 1) % k], inner[(s + 1) % k]]
            out.append(np.array(q[:3]))
            if t0 > 0:
                out.append(np.array([q[0], q[2], q[3]]))
    return out


def regular(radius: float, sides: int, z: float, up: bool) -> np.ndarray:
    t = 2 * np.pi * np.arange(sides) / sides
    p = np.stack([radius * np.cos(t), radius * np.sin(t), np.full(sides, z)], axis=1)
    return p if up else p[::-1]


def sphere(radius: float, subdivisions: int, inward: bool) -> list[np.ndarray]:
    import trimesh

    mesh = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    faces = mesh.faces[:, ::-1] if inward else mesh.faces
    return list(np.asarray(mesh.vertices)[faces])


def prism(radius: float, rows: int, outward: bool, sides: int = SIDES) -> list[np.ndarray]:
    """The side of a regular prism about the z axis from z = 0 to 1, its corners on the
    circle of ``radius``: each facet cut into ``rows`` rectangles along the axis, each of two
    triangles (``rows`` 0: the facets whole), facing out or in."""
    t = 2 * np.pi * np.arange(sides + 1) / sides
    ring = np.stack([radius * np.cos(t), radius * np.sin(t)], axis=1)
    out = []
    for k in range(sides):
        a, b = ring[k], ring[k + 1]
        if not outward:
            a, b = b, a
        facet = (lambda u, v, a=a, b=b: (*(a + u * (b - a)), v))
        if rows == 0:
            out.append(np.array([facet(0, 0), facet(1, 0), facet(1, 1), facet(0, 1)], float))
            continue
        g = np.linspace(0, 1, rows + 1)
        for lo, hi in zip(g[:-1], g[1:]):
            p = [facet(0, lo), facet(1, lo), facet(1, hi), facet(0, hi)]
            out += [np.array([p[0], p[1], p[2]], float), np.array([p[0], p[2], p[3]], float)]
    return out


def cases(quick: bool):
    """(case, size label, emitter polygons, receiver polygons, obstacle polygons,
    reference)."""
    plates = QUICK_PLATES if quick else PLATES
    for n in plates:
        floor = plate(n, lambda u, v: (u, v, 0))
        yield ("parallel plates", f"n={n}", floor, plate(n, lambda u, v: (v, u, 1.0)), [],
               cf.parallel_rectangles(1, 1, 1))
        yield ("perpendicular plates", f"n={n}", floor, plate(n, lambda u, v: (v, 0, u)), [],
               cf.perpendicular_rectangles(1, 1, 1))
    lower, upper = regular(1.0, SIDES, 0.0, True), regular(0.5, SIDES, 0.8, False)
    whole = polygon_to_polygon(lower[None], upper[None])[0] / (
        SIDES / 2 * np.sin(2 * np.pi / SIDES))
    for rings in (QUICK_RINGS if quick else RINGS):
        yield ("coaxial discs", f"rings={rings}", disc(lower, rings), disc(upper, rings), [],
               whole)
    facets = float(view_factor(prism(0.5, 0, True), prism(1.0, 0, False), method="analytic"))
    for rows in (QUICK_ROWS if quick else ROWS):
        yield ("coaxial cylinders", f"rows={rows}", prism(0.5, rows, True),
               prism(1.0, rows, False), [], facets)
    for level in (QUICK_SPHERES if quick else SPHERES):
        yield ("sphere in sphere", f"subdiv={level}", sphere(0.5, level, False),
               sphere(1.0, level, True), [], 1.0)
    low = 0.5 - SHADE / 2
    shaded = cf.squares_shaded_midway(1.0, SHADE)
    for n in plates:
        shade = plate(max(1, n // 4), lambda u, v: (low + SHADE * v, low + SHADE * u, 0.5))
        yield ("plates shaded midway", f"n={n}", plate(n, lambda u, v: (u, v, 0)),
               plate(n, lambda u, v: (v, u, 1.0)), shade, shaded)


def _pyviewfactor():
    try:
        import pyviewfactor
    except ImportError:
        return None
    return pyviewfactor


def _peer(pvf, emitter, receiver) -> tuple[float, float]:
    """pyviewfactor's factor between the two surfaces (from its matrix over both), seconds."""
    patches = Patches.from_polygons(emitter + receiver, GREY)
    mesh = patches.to_pyvista()
    start = time.perf_counter()
    matrix = np.asarray(pvf.compute_viewfactor_matrix(mesh)).T     # F[i, j]: i to j
    seconds = time.perf_counter() - start
    n = len(emitter)
    areas = patches.areas[:n]
    return float((areas[:, None] * matrix[:n, n:]).sum() / areas.sum()), seconds


def bench_viewfactors(quick=False) -> list[dict]:
    """Prints the table; returns a dict per case and size."""
    quick = quick or quick_mode()
    pvf = _pyviewfactor()
    if pvf is not None:          # numba compiles on first use: not counted
        small = plate(2, lambda u, v: (u, v, 0))
        _peer(pvf, small, plate(2, lambda u, v: (v, u, 1.0)))
    print("prosim bench viewfactors: view_factor(method='auto') between meshes; "
          f"pyviewfactor {getattr(pvf, '__version__', 'not installed')} up to {PEER_LIMIT} "
          "triangles a surface", flush=True)
    print(f"{'case':22s} {'size':10s} {'triangles':>9s} {'factor':>10s} {'error':>9s} "
          f"{'s':>7s} {'pyviewfactor':>12s} {'error':>9s} {'s':>7s}", flush=True)
    records = []
    for case, size, emitter, receiver, obstacles, reference in cases(quick):
        times = []
        for _ in range(1 if len(emitter) > TIMED_ONCE_ABOVE else REPEATS):
            start = time.perf_counter()
            factor = view_factor(emitter, receiver, obstacles=obstacles)
            times.append(time.perf_counter() - start)
        seconds = statistics.median(times)
        record = {"case": case, "size": size, "triangles": len(emitter),
                  "factor": float(factor), "reference": reference,
                  "error": float(factor) - reference, "seconds": seconds,
                  "method": factor.reason}
        peer = ""
        if pvf is not None and len(emitter) <= PEER_LIMIT and not obstacles:
            value, peer_seconds = _peer(pvf, emitter, receiver)
            record.update({"pyviewfactor": value, "pyviewfactor error": value - reference,
                           "pyviewfactor seconds": peer_seconds})
            peer = f"{value:12.6f} {value - reference:9.1e} {peer_seconds:7.2f}"
        print(f"{case:22s} {size:10s} {len(emitter):9d} {float(factor):10.6f} "
              f"{float(factor) - reference:9.1e} {seconds:7.2f} {peer}", flush=True)
        records.append(record)
    return records


def readme_table(records: list[dict], seconds: float) -> str:
    """The README's table of a full run (:mod:`prosim.bench.readme`): a line saying how it
    was run, and a row per case and size."""
    import os

    pvf = _pyviewfactor()
    peer = (f"pyviewfactor {pvf.__version__} beside it up to {thousands(PEER_LIMIT)} "
            "triangles a surface, on its matrix over both meshes, without obstacles"
            if pvf is not None else "pyviewfactor not installed")
    lines = [caption(f"`prosim bench viewfactors`: {minutes(seconds)} here, "
                     f"{os.cpu_count()} cores, one run, seconds the median of {REPEATS} up to "
                     f"{thousands(TIMED_ONCE_ABOVE)} triangles a surface; {peer}:"), "",
             "| case | triangles a surface | factor | error | s | pyviewfactor error | s |",
             "|---|---|---|---|---|---|---|"]
    named = set()
    for r in records:
        label = r["case"]
        if label in REFERENCES and label not in named:
            label = f"{label} ({REFERENCES[label]})"
            named.add(r["case"])
        theirs = (f"{scientific(r['pyviewfactor error'])} | {r['pyviewfactor seconds']:.2f}"
                  if "pyviewfactor" in r else "- | -")
        lines.append(f"| {label} | {thousands(r['triangles'])} | {r['factor']:.6f} | "
                     f"{scientific(r['error'])} | {r['seconds']:.2f} | {theirs} |")
    worst = max(records, key=lambda r: abs(r["error"]))
    large = [r for r in records if r["triangles"] > TIMED_ONCE_ABOVE]
    summary = (f"The largest error is {scientific(abs(worst['error']))} ({worst['case']}, "
               f"{thousands(worst['triangles'])} triangles a surface)")
    if large:
        slowest = max(large, key=lambda r: r["seconds"])
        summary += (f"; the slowest mesh of more than {thousands(TIMED_ONCE_ABOVE)} triangles "
                    f"a surface took {slowest['seconds']:.1f} s ({slowest['case']})")
    lines += ["", caption(summary + ".")]
    return "\n".join(lines) + "\n"
