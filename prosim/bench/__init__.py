"""Benchmarks: they print figures (medians over repeats); tests never assert a time."""
from __future__ import annotations

import contextlib
import os
import platform
import statistics
import sys
import time

from ..errors import ProsimError
from ..files import refuse_overwrite, write_text
from ..patches import default_max_edge, make_patches
from ..quick import quick as quick_mode
from ..report import to_json
from ..scene.loader import available_scenes, load_scene
from .adaptive import bench_adaptive, refuse_earlier_pictures
from .adaptive import readme_table as adaptive_table
from .formfactors import bench_formfactors
from .fronts import fronts_table, readme_fronts
from . import hierarchical
from .hierarchical import bench_hierarchical
from .readme import README, keep_transcript, marked_block, replace_table
from .viewfactors import bench_viewfactors
from .viewfactors import readme_table as viewfactors_table
from .hierarchical import refuse_earlier_pictures as refuse_earlier_hierarchical
from .peers import bench_peers
from .peers import readme_table as peers_table
from .plots import plot_all
from .scaling import bench_scaling
from .scaling import readme_table as scaling_table
from .solvers import bench_solvers
from .solvers import readme_table as solvers_table


def _median_time(function, repeats):
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def bench_scenes(quick=False) -> list[dict]:
    """Per scene: CSG (load + booleans) and meshing time, patch counts at two patch sizes.
    Prints them; returns a dict per scene."""
    repeats = 1 if quick or quick_mode() else 3
    print(f"prosim bench scenes: median of {repeats} runs; {os.cpu_count()} cores, "
          f"Python {platform.python_version()}")
    print(f"{'scene':18s} {'csg s':>7s} {'h1':>7s} {'patches':>8s} {'mesh s':>7s} "
          f"{'h2':>7s} {'patches':>8s} {'mesh s':>7s} {'min angle':>9s} {'max aspect':>10s}")
    records = []
    for name in available_scenes():
        csg, scene = _median_time(lambda: load_scene(name), repeats)
        record = {"scene": name, "csg seconds": csg}
        h1 = default_max_edge(scene)
        h2 = 0.1 if name.startswith("room") else h1 / 2
        row = [f"{name:18s} {csg:7.2f}"]
        for h in (h1, h2):
            t, patches = _median_time(lambda: make_patches(scene, max_edge=h), repeats)
            row.append(f"{h:7.3f} {patches.n:8d} {t:7.2f}")
            record.setdefault("meshes", []).append({"max_edge": h, "patches": patches.n,
                                                    "seconds": t})
        q = patches.quality()
        row.append(f"{q['min_triangle_angle']:9.1f} {q['max_quad_aspect']:10.2f}")
        print(" ".join(row), flush=True)
        records.append({**record, "min triangle angle": q["min_triangle_angle"],
                        "max quad aspect": q["max_quad_aspect"]})
    return records


def benches() -> dict:
    """name -> bench function (each prints its figures and returns them)."""
    return {"scenes": bench_scenes, "formfactors": bench_formfactors, "solvers": bench_solvers,
            "adaptive": bench_adaptive, "scaling": bench_scaling, "peers": bench_peers,
            "hierarchical": bench_hierarchical, "viewfactors": bench_viewfactors}


def machine() -> dict:
    """What the figures were measured on: processor, cores, memory, versions."""
    import importlib.metadata as metadata

    import psutil

    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as info:
            model = next(line.split(":", 1)[1].strip() for line in info
                         if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    versions = {}
    for package in ("prosim", "numpy", "scipy", "jax", "embreex", "pyvista", "build123d",
                    "manifold3d", "nlopt", "pyviewfactor"):
        try:
            versions[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            pass
    try:
        import jax
        devices = [str(d) for d in jax.devices()]
    except Exception:       # jax is a dependency; a broken backend must not stop the record
        devices = []
    return {"processor": model, "cores": os.cpu_count(), "system": platform.platform(),
            "python": platform.python_version(),
            "memory GiB": round(psutil.virtual_memory().total / 2 ** 30, 1),
            "jax devices": devices, "versions": versions,
            "date": time.strftime("%Y-%m-%d %H:%M:%S %Z")}


class Tee:
    """Writes to the terminal and keeps a copy: what a bench printed, for bench.json and
    docs/bench/, and what a picture recipe printed, for docs/pictures/."""

    def __init__(self, stream):
        import io
        self.stream, self.copy = stream, io.StringIO()

    def write(self, text):
        self.copy.write(text)
        return self.stream.write(text)

    def flush(self):
        self.stream.flush()

    @staticmethod
    @contextlib.contextmanager
    def printing():
        """Within it, what is printed goes to the terminal as always and into the StringIO
        it yields."""
        tee = Tee(sys.stdout)
        with contextlib.redirect_stdout(tee):
            yield tee.copy


def run(what: str = "all", quick: bool = False, out="prosim-bench", force: bool = False,
        readme: bool = False):
    """One bench by name, or ``"all"``: every bench in turn, then ``out/bench.json`` (the
    machine, and per bench its seconds, returned figures and printed text) and the plots
    (``out/*.png``, :mod:`prosim.bench.plots`). pyviewfactor missing: that bench is skipped
    with the install hint in the JSON. ``readme``: one bench, at full size, and its table
    in the README made again from what it measured (:mod:`prosim.bench.readme`)."""
    if readme:
        return _into_readme(what, quick)
    from pathlib import Path

    table = benches()
    out = Path(out)
    # the benches that write files write them under ``out``
    writes = {"adaptive": lambda quick: bench_adaptive(quick, out / "adaptive", force=force),
              "hierarchical": lambda quick: bench_hierarchical(quick, out / "hierarchical",
                                                               force=force)}
    if what != "all":
        return writes.get(what, table[what])(quick=quick)
    refuse_overwrite(out / "bench.json", force, "an earlier bench", "give another --out")
    refuse_earlier_pictures(out / "adaptive", force=force, quick=quick)
    refuse_earlier_hierarchical(out / "hierarchical", force=force, quick=quick)
    record = {"machine": machine(), "quick": bool(quick or quick_mode()),
              "benches": {}}
    for name, bench in table.items():
        bench = writes.get(name, bench)
        print(f"\n===== prosim bench {name}", flush=True)
        start = time.perf_counter()
        try:
            with Tee.printing() as printed:
                figures = bench(quick=quick)
            entry = {"figures": figures}
        except ProsimError as exc:          # an optional extra that is not installed
            print(f"skipped: {exc}", flush=True)
            entry = {"skipped": str(exc)}
        record["benches"][name] = {"seconds": time.perf_counter() - start, **entry,
                                   "printed": printed.getvalue()}
    out.mkdir(parents=True, exist_ok=True)
    write_text(out / "bench.json", to_json(record))
    pictures = plot_all(record, out)
    print(f"\nwrote {out / 'bench.json'} and {', '.join(str(p) for p in pictures)}")
    return record


def _in_scratch(bench, **settings):
    """A full-size run of a bench that draws pictures, drawing them into a scratch folder
    (``prosim pictures`` makes docs/'s)."""
    import tempfile

    with tempfile.TemporaryDirectory() as pictures:
        return bench(out=pictures, **settings)


def _hierarchical(**sections):
    """A run of some sections of ``prosim bench hierarchical`` (the others left out)."""
    return _in_scratch(bench_hierarchical, **{
        "cases": {}, "eps_values": (), "thresholds": (), "leaves_eps": (), "scaling_eps": (),
        "shadow_cases": {}, **sections})


def _hierarchical_fine():
    """two_boxes against a full reference of edge 0.0625 (11 488 elements: FULL_LIMIT
    raised for it, a 1 GB matrix)."""
    limit, hierarchical.FULL_LIMIT = hierarchical.FULL_LIMIT, 12_000
    try:
        return _hierarchical(cases={"two_boxes": (1.0, 0.0625)}, eps_values=(1e-4, 1e-5, 3e-6),
                             leaves_eps=(1e-5,), thresholds=(7e-4,))
    finally:
        hierarchical.FULL_LIMIT = limit


# the tables the README quotes, by bench: (marker, what runs, its table of what that printed)
# (what runs: None, the bench at full size; else the run of the settings the README names)
README_TABLES = {
    "viewfactors": [("viewfactors", None, viewfactors_table)],
    "solvers": [("solvers", None, solvers_table)],
    "peers": [("peers", None, peers_table)],
    "scaling": [("scaling", None, scaling_table)],
    "adaptive": [("adaptive", lambda: _in_scratch(bench_adaptive), adaptive_table)],
    "hierarchical": [
        ("hierarchical_scaling", lambda: _hierarchical(
            scaling_eps=(1e-2, 1e-3, 1e-4, 1e-5, 3e-6, 1e-6)), hierarchical.scaling_table),
        ("hierarchical_accuracy", lambda: _hierarchical(
            cases={"two_boxes": (1.0, 0.125)}, eps_values=(1e-3, 1e-4, 1e-5),
            leaves_eps=(1e-4,), thresholds=(1.4e-3,)), hierarchical.accuracy_table),
        ("hierarchical_accuracy_fine", _hierarchical_fine, hierarchical.accuracy_table),
        ("hierarchical_shadows", lambda: _hierarchical(shadow_cases=None),
         hierarchical.shadows_table)],
    "compare": [("compare", readme_fronts, fronts_table)]}       # prosim compare --readme


def _into_readme(what: str, quick: bool, readme=None):
    """Run what makes bench ``what``'s README tables, write each table between its markers
    and keep what its run printed beside it (:func:`prosim.bench.readme.keep_transcript`);
    ``readme`` another README than the checkout's (a test's)."""
    readme = README if readme is None else readme
    if what not in README_TABLES:
        raise ProsimError(f"--readme: the README quotes no table of bench {what!r}; those "
                          f"it quotes: {', '.join(README_TABLES)}")
    if quick or quick_mode():
        raise ProsimError("--readme writes a full run's figures: leave out --quick and "
                          "PROSIM_QUICK")
    for marker, _, _ in README_TABLES[what]:
        marked_block(marker, readme)        # before minutes of work: the markers are there
    command = "prosim compare --readme" if what == "compare" else f"prosim bench {what} --readme"
    records = []
    for marker, run_it, table in README_TABLES[what]:
        start = time.perf_counter()
        with Tee.printing() as printed:
            records = run_it() if run_it is not None else benches()[what](quick=False)
        seconds = time.perf_counter() - start
        # what the run printed first: a table that fails to format loses none of its figures
        kept = keep_transcript(marker, printed.getvalue(), command, readme)
        path = replace_table(marker, table(records, seconds), readme)
        print(f"wrote the {marker} table into {path}, and what its run printed into {kept}")
    return records
