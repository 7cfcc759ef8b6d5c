"""``prosim bench adaptive``: adaptive subdivision against uniform meshes, error for error.

Per scene, the same coarse patches shoot light in every run (substructuring); what changes
is where the receiving elements are:

* a *reference*: every patch split until no edge is longer than ``fine``;
* *uniform* meshes: split until no edge is longer than 2 ``fine``, 4 ``fine`` ...;
* *adaptive* meshes: :func:`prosim.adaptive.refine` from the patches at falling thresholds,
  by each criterion: ``max`` (no element differs from its neighbours by more than the
  threshold: the worst error) and ``rms`` (no element adds more than the threshold's square
  to the squared RMS: the error on the whole), never finer than the finest uniform mesh
  (``min_edge`` = 2 ``fine``), so that the reference resolves both; and ``rms four-way``,
  ``rms`` with every split into four (``anisotropic=False``): what halving quads across
  the change buys.

Uniform meshes halve a quad that is too long one way only (:meth:`Hierarchy.until`), as
adaptive ones may: a thin patch becomes a row of elements, not a grid of slivers.

Read the comparison at uniform h = 4 ``fine``, the finest uniform mesh coarser than the
adaptive meshes' ``min_edge`` (at 2 ``fine`` they can only coarsen it). ``room``'s
reference is twice as fine as ``angled_boxes``' (edge 0.03125: 441 549 elements, 7.9 GB
of factors, most of the bench's hour): its 2 225 patches, 1 860 of them facets of the
furniture and lamps, are elements of every mesh, and at h = 0.25 they are most of a
third of the uniform mesh; at h = 0.125 the light on the surfaces is what the meshes
differ in.

Errors are :func:`prosim.adaptive.mesh_error` at the reference's element centres, of each
mesh's radiosity held constant over each element (``flat``: the patch radiosity) and as
Gouraud shading shows it (``gouraud``), RMS (area-weighted) and max of the luminance
difference over the mean luminance of the surfaces that do not emit, with luminance clipped
at the picture's white (what a picture can show). The last column is the flat RMS without
the clip: it is dominated by a band a few centimetres wide where the lamps' edges, which
stand out of the ceiling, light it from up close (up to 20 times the mean radiosity there),
which no mesh here resolves. Time is everything from the hierarchy to the solved elements:
factors, solves, and for adaptive every round.

How converged the reference is: if the uniform meshes' errors fall as h^p, the reference's
own error is about e(2 fine) / (2^p - 1); the observed p and that estimate are printed.
The element factors are exact where a patch is in plain view (see
:func:`prosim.formfactors.elements.element_factors`), so the hemicube's aliasing is small
beside these errors: 0.6 % flat RMS at resolution 32 against 128 on ``angled_boxes`` at
h = 0.25.
"""
from __future__ import annotations

import math
import os
import time
from pathlib import Path

from ..adaptive import mesh_error, refine, substructure
from ..errors import ProsimError
from ..files import refuse_overwrite
from ..formfactors import get_method
from ..patches import make_patches
from ..patches.hierarchy import Hierarchy
from ..photometry import KEY, auto_exposure
from ..quick import quick as quick_mode
from ..render import render
from ..scene.loader import load_scene
from .readme import caption, minutes, thousands

# scene: (patch size of the coarse mesh, reference element size); quick: a coarser reference
CASES = {"angled_boxes": (1.0, 0.0625), "room": (1.25, 0.03125)}
QUICK_CASES = {"angled_boxes": (1.0, 0.25), "room": (1.25, 0.5)}
THRESHOLDS = {"max": (0.4, 0.2, 0.1, 0.05, 0.025),
              "rms": (4e-3, 2e-3, 1.4e-3, 1e-3, 7e-4, 5e-4, 3.5e-4, 2.5e-4, 1.7e-4, 1.2e-4),
              "rms four-way": (1.4e-3, 1e-3, 7e-4, 3.5e-4, 2.5e-4, 1.7e-4)}
# each series: refine's criterion, and whether it may halve quads (four-way: what halving buys)
SERIES = {"max": ("max", True), "rms": ("rms", True), "rms four-way": ("rms", False)}
PICTURED = {"max": 0.1, "rms": 1.4e-3}    # the runs drawn, beside the uniform mesh nearest


def bench_adaptive(quick=False, out="prosim-bench/adaptive", cases=None,
                   thresholds=None, force: bool = False) -> list[dict]:
    """Prints the tables and writes the pictures into ``out`` (earlier pictures there only
    with ``force``: refused before any work); returns a dict per mesh measured.

    ``cases`` ({scene: (patch size, reference element size)}) and ``thresholds``
    ({series of :data:`SERIES`: thresholds}; the run of each series in :data:`PICTURED`
    nearest its threshold there is drawn) replace :data:`CASES` and :data:`THRESHOLDS`:
    e.g. ``cases={"room": (1.25, 0.0625)}``, a reference a quarter the size (110 800
    elements; read it at h = 0.25), and ``thresholds={"rms": (1e-3, 7e-4)}``.
    """
    quick = quick or quick_mode()
    method = get_method("hemicube", resolution=16 if quick else 32)
    out = Path(out)
    if cases is None:
        cases = QUICK_CASES if quick else CASES
    thresholds = THRESHOLDS if thresholds is None else thresholds
    unknown = sorted(set(thresholds) - set(SERIES))
    if unknown:
        raise ProsimError(f"bench_adaptive: no series {unknown}; thresholds are keyed by "
                          f"{list(SERIES)}")
    refuse_earlier_pictures(out, cases, thresholds, force)
    out.mkdir(parents=True, exist_ok=True)
    print(f"prosim bench adaptive: hemicube {method.resolution}, {os.cpu_count()} cores; "
          f"pictures in {out}/")
    records = []
    for scene_name, (base, fine) in cases.items():
        patches = make_patches(load_scene(scene_name), max_edge=base)
        root = Hierarchy.of(patches)
        start = time.perf_counter()
        reference_tree = root.until(fine)
        reference = substructure(reference_tree, method, progress=True).element_solution.radiosity
        print(f"\n{scene_name}: {patches.n} patches shoot; reference: elements of edge <= "
              f"{fine:g}, {len(reference_tree.leaves)} elements, "
              f"{time.perf_counter() - start:.1f} s", flush=True)

        white = KEY / auto_exposure(reference_tree.elements(), reference)

        def error(tree, elements):
            """flat RMS, max, Gouraud RMS, max (clipped at white), flat RMS unclipped"""
            b = elements.radiosity
            return (*mesh_error(tree, b, reference_tree, reference, "flat", white),
                    *mesh_error(tree, b, reference_tree, reference, "gouraud", white),
                    mesh_error(tree, b, reference_tree, reference, "flat")[0])

        print(f"{'mesh':24s} {'elements':>9s} {'seconds':>8s} {'flat rms':>9s} {'max':>7s} "
              f"{'gouraud rms':>11s} {'max':>7s} {'unclipped rms':>13s}")

        def line(label, tree, seconds, errors, extra=""):
            records.append({"scene": scene_name, "mesh": label, "elements": len(tree.leaves),
                            "seconds": seconds, **dict(zip(
                                ("flat rms", "flat max", "gouraud rms", "gouraud max",
                                 "unclipped flat rms"), errors))})
            print(f"{label:24s} {len(tree.leaves):9d} {seconds:8.2f} {errors[0]:9.4f} "
                  f"{errors[1]:7.3f} {errors[2]:11.4f} {errors[3]:7.3f} {errors[4]:13.4f}"
                  f"{extra}", flush=True)

        uniform = []
        h = 2 * fine
        while h < 2 * base:
            start = time.perf_counter()
            tree = root.until(h)
            solved = substructure(tree, method).element_solution    # not its (m, n) factors
            seconds = time.perf_counter() - start
            uniform.append((h, tree, solved, seconds, *error(tree, solved)))
            line(f"uniform h={h:g}", tree, seconds, uniform[-1][4:])
            h *= 2
        # every adaptive series begins where refine does: each patch one element
        start = time.perf_counter()
        whole = substructure(root, method).element_solution
        seconds = time.perf_counter() - start
        patches_only = (math.inf, root, whole, seconds, *error(root, whole))
        line("patches", root, seconds, patches_only[4:])
        series = {}
        for name, values in thresholds.items():
            criterion, anisotropic = SERIES[name]
            runs = series[name] = [patches_only]
            for threshold in values:
                start = time.perf_counter()
                refined = refine(patches, method, threshold=threshold, max_depth=64,
                                 min_edge=2 * fine, criterion=criterion,
                                 anisotropic=anisotropic)
                seconds = time.perf_counter() - start
                runs.append((threshold, refined.hierarchy, refined.result.element_solution, seconds,
                             *error(refined.hierarchy, refined.result.element_solution)))
                tree = refined.hierarchy
                halved = int(((tree.children[:, 0] >= 0) & (tree.children[:, 2] < 0)).sum())
                line(f"{name} t={threshold:g}", tree, seconds, runs[-1][4:],
                     f"  ({len(refined.rounds)} rounds, {halved} halved)")

        columns = (("flat rms", 4), ("flat max", 5), ("gouraud rms", 6), ("gouraud max", 7))
        print("equal error: uniform's elements (and seconds) over adaptive's, interpolated "
              "log-log along the adaptive runs ('-': no adaptive run is as accurate)")
        print(f"{'uniform':10s} {'series':13s}" +
              "".join(f" {name:>16s}" for name, _ in columns))
        for h, tree, _, seconds, *errors in uniform:
            for name, runs in series.items():
                cells = []
                ratios = {"scene": scene_name, "mesh": "equal error", "uniform h": h,
                          "series": name}
                for key, column in columns:
                    at = _at_equal_error(runs, column, errors[column - 4])
                    cells.append("-" if at is None else
                                 f"{len(tree.leaves) / at[0]:.1f}x ({seconds / at[1]:.1f}x)")
                    ratios[key] = None if at is None else \
                        (len(tree.leaves) / at[0], seconds / at[1])
                records.append(ratios)
                print(f"{'h=' + f'{h:g}':10s} {name:13s}" +
                      "".join(f" {c:>16s}" for c in cells))
            if len(tree.leaves) < 3 * patches.n:
                print(f"{'':10s} (3x fewer than {len(tree.leaves)} elements is fewer than the "
                      f"{patches.n} patches: no refinement of them can be that small)")
        if len(uniform) >= 2 and uniform[1][4] > uniform[0][4] > 0:
            order = math.log2(uniform[1][4] / uniform[0][4])
            print(f"reference: observed order p = {order:.2f} (flat RMS, the two finest uniform "
                  f"meshes); its own flat RMS error is about "
                  f"{uniform[0][4] / (2 ** order - 1):.4f}")
            records.append({"scene": scene_name, "mesh": "reference", "edge": fine,
                            "elements": len(reference_tree.leaves), "order": order,
                            "own flat rms": uniform[0][4] / (2 ** order - 1),
                            "patches": patches.n, "read at": 4 * fine})
        print(f"read it at h={4 * fine:g}: the finest uniform mesh coarser than the adaptive "
              f"meshes' smallest elements (min_edge {2 * fine:g})")
        for name, runs in series.items():
            if name not in PICTURED:
                continue
            shown = min(runs[1:], key=lambda run: abs(math.log(run[0] / PICTURED[name])))
            nearest = min(uniform, key=lambda u: abs(len(u[1].leaves) - len(shown[1].leaves)))
            _pictures(out, scene_name, name, nearest, shown)
    return records


def _at_equal_error(runs, column, target):
    """(elements, seconds) where the runs' error (``column`` of each run's tuple) crosses
    ``target``, interpolated log-log between the two runs around it; None if no run is as
    accurate."""
    runs = sorted(runs, key=lambda run: len(run[1].leaves))
    for coarse, fine in zip(runs, runs[1:]):
        e0, e1 = coarse[column], fine[column]
        if e0 > target >= e1 and e0 > e1 > 0:
            w = math.log(e0 / target) / math.log(e0 / e1)
            n = math.exp((1 - w) * math.log(len(coarse[1].leaves)) +
                         w * math.log(len(fine[1].leaves)))
            return n, math.exp((1 - w) * math.log(coarse[3]) + w * math.log(fine[3]))
    if runs and runs[0][column] <= target:
        return len(runs[0][1].leaves), runs[0][3]
    return None


def refuse_earlier_pictures(out, cases=None, thresholds=None, force: bool = False,
                            quick: bool = False) -> None:
    """A ProsimError, before any work, if a picture the bench would write is in ``out``
    and ``force`` is not set."""
    if cases is None:
        cases = QUICK_CASES if quick or quick_mode() else CASES
    thresholds = THRESHOLDS if thresholds is None else thresholds
    for scene_name in cases:
        for name in (n for n in PICTURED if n in thresholds):
            for label in ("uniform", "adaptive"):
                refuse_overwrite(_picture(Path(out), scene_name, name, label), force,
                                 "an earlier bench's picture", "give another --out")


def _picture(out: Path, scene_name: str, criterion: str, label: str) -> Path:
    return out / f"{scene_name}_{criterion}_{label}_mesh.png"


def _pictures(out, scene_name, criterion, uniform, adaptive):
    """The element meshes over the shaded images: an adaptive one (by ``criterion``) and
    the uniform one nearest it in size."""
    for label, run in (("uniform", uniform), ("adaptive", adaptive)):
        path = _picture(out, scene_name, criterion, label)
        render(run[2], filename=path, wireframe=True, size=(1024, 768))
        print(f"  {path}: {len(run[1].leaves)} elements")


SERIES_LABELS = {"max": '`"max"`', "rms": '`"rms"`', "rms four-way": '`"rms"`, four-way'}


def readme_table(records: list[dict], seconds: float) -> str:
    """The README's equal-error table (:mod:`prosim.bench.readme`): per scene, at uniform
    h = 4 x the reference's edge (every series) and 8 x (``rms``), uniform's elements and
    seconds over adaptive's at the same flat and Gouraud RMS and max; then each reference,
    its observed order and its own error."""
    references = {r["scene"]: r for r in records if r["mesh"] == "reference"}
    lines = [caption(f"`prosim bench adaptive`: {minutes(seconds)} here, {os.cpu_count()} "
                     "cores, one run; elements, and in brackets seconds, of uniform over "
                     "adaptive at equal error ('-': no adaptive run is as accurate):"), "",
             "| scene, uniform h | series | flat RMS | flat max | Gouraud RMS | Gouraud max |",
             "|---|---|---|---|---|---|"]
    for r in records:
        if r["mesh"] != "equal error" or r["scene"] not in references:
            continue
        read_at = references[r["scene"]]["read at"]
        if not (math.isclose(r["uniform h"], read_at) or
                (math.isclose(r["uniform h"], 2 * read_at) and r["series"] == "rms")):
            continue
        cells = ["-" if r[key] is None else f"{r[key][0]:.1f}× ({r[key][1]:.1f}×)"
                 for key in ("flat rms", "flat max", "gouraud rms", "gouraud max")]
        lines.append(f"| `{r['scene']}`, {r['uniform h']:g} | "
                     f"{SERIES_LABELS.get(r['series'], r['series'])} | " + " | ".join(cells)
                     + " |")
    said = [f"`{name}`: {thousands(r['patches'])} patches, a reference of {thousands(r['elements'])} "
            f"elements of edge {r['edge']:g}, observed order {r['order']:.2f}, its own flat "
            f"RMS error about {r['own flat rms']:.3f}" for name, r in references.items()]
    return "\n".join(lines) + "\n\n" + caption("; ".join(said) + ".") + "\n"
