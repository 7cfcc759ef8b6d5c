"""``prosim bench hierarchical``: hierarchical radiosity against uniform and adaptive meshes.

Per scene, the coarse patches (:func:`prosim.patches.make_patches` at the case's patch
size) are the input of every run; what changes is how the light between them is resolved:

* a *reference*: every patch split until no edge is longer than ``fine``, and the *full*
  system on those elements solved (every element shoots and receives: ``direct`` on
  ``nishita`` factors, exact shadows) where there are at most :data:`FULL_LIMIT` elements
  (its dense matrix), else substructured (:func:`prosim.adaptive.substructure`, hemicube
  32; quick: 16; the exact factors where a patch is in plain view taken as area means
  over each element, ``exact_order``), as ``prosim bench adaptive`` does. Why the full
  solve where it fits: substructuring lets each coarse *patch* shoot its mean, and that
  alone is 6.1 % flat RMS on ``two_boxes`` (elements of 0.125 from patches of 1: the
  ceiling over the lamp shoots its mean, not its bright spot); a solver whose nodes shoot
  at every level (hierarchical radiosity does) was marked down against that reference by
  the reference's own error (on ``two_boxes``, the full solve on uniform elements of 0.25
  is 4.4 % from the full reference, substructuring on the same elements 7.4 %).
  Where the reference is substructured, the same holds against it;
* *hierarchical*: :func:`prosim.hierarchical.solve` at falling ``eps`` (a link is refined
  while its oracle is over eps times the emitted power), its nodes no smaller than
  ``min_area`` = (2 ``fine``)^2, so that its leaves nest in the reference's elements and
  are no finer than the finest uniform mesh;
* *uniform* meshes at h = 4 ``fine`` and 2 ``fine``, substructured (``uniform``) and, with
  a full reference, solved in full the same way (``full``);
* *adaptive* ``rms`` meshes (:func:`prosim.adaptive.refine`, ``criterion="rms"``,
  ``min_edge`` = 2 ``fine``): today's best adaptive series, for the comparison at equal
  error.

Errors are :func:`prosim.adaptive.mesh_error` at the reference's element centres, as in
``prosim bench adaptive``: RMS (area-weighted) and max of the luminance difference over the
mean luminance of the surfaces that do not emit, luminance clipped at the picture's white;
``flat`` holds each leaf's radiosity constant over it, ``gouraud`` interpolates it from its
vertices; ``unclipped`` is the flat RMS without the clip (what an area mean is best at:
where light beside a lamp is far above white, a leaf's mean is over white where most of
the reference's elements in it are not, and the clip counts that against it). A run whose
leaves do not nest in the reference (``locate`` refuses) has its
errors printed as ``n/a`` with the reason. Time and the memory peak are those of the whole
solve (:func:`prosim.memory.measured`: the rise of this process's peak, in MiB; each size
of the cost-against-size table in a process of its own): for
hierarchical, links, visibility rays, refinement passes and sweeps; for the others, the
factors, the solves and every adaptive round.

How converged the reference is: if the uniform meshes' errors (the ``full`` ones where
there are) fall as h^p, the reference's own error is about e(2 fine) / (2^p - 1); the
observed p and that estimate are printed. A hierarchical run is measured against the
reference, so its error cannot fall far below the reference's own, whatever eps.

Then, per scene, the fastest hierarchical run within 2 % flat RMS, against the adaptive
``rms`` run of nearest flat RMS (its seconds and leaves over the adaptive run's).

Last, cost against size on ``room``: hierarchical at falling eps, ``min_area``
:data:`SCALING_MIN_AREA` of the patches' total area and up to 2 000 000 leaves (the
solver's default min_area, 1e-4 of the total, would floor the leaves at about 10^4: on
``room`` eps 1e-5 then makes 11 182 leaves and links pile up at the floor, growing as
leaves^1.9, which measures the floor and not the method); leaves, links, seconds, memory
peak, and what the dense form-factor matrix of as many elements would take (8 n^2 bytes);
then the exponents of links and seconds against leaves (least squares, log-log, over the
runs of at least 1000 leaves). Hierarchical radiosity is meant to have links and time
grow about linearly with the leaves, where the dense matrix grows as their square.

A picture per scene of the most accurate hierarchical run's leaves (flat shading, with the
wireframe) is written into ``out``.

And the shadows, under ``room``'s table and around ``angled_boxes``' boxes: each leaf of a
hierarchical run classed by its direct visibility of the emitters (lit, penumbra, umbra;
:mod:`prosim.hierarchical.shadows`), the count and median area of each class, and a
picture of the leaves coloured by that visibility, with their edges
(``SCENE_hierarchical_shadows.png``). The last column, the lit leaves' median area over
the penumbra's, is over 1 where refinement makes the elements finer in the shadows' edges
than in the light (measured: it does not, with the power oracles; see README).
"""
from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np

from ..adaptive import mesh_error, refine, substructure
from ..errors import MeshError
from ..files import refuse_overwrite
from ..formfactors import form_factors, get_method
from ..hierarchical import solve as hierarchical_solve
from ..hierarchical.shadows import CLASSES, LIT, UMBRA, shadow_mesh
from ..hierarchical.shadows import ORDER as SHADOW_ORDER
from ..memory import in_fresh_process, measured
from ..patches import make_patches
from ..patches.hierarchy import Hierarchy
from ..photometry import KEY, auto_exposure
from ..quick import quick as quick_mode
from ..render import render
from ..scene.loader import load_scene
from ..solvers import solve
from .readme import caption, minutes, thousands

# scene: (patch size of the coarse mesh, reference element size); quick: a coarser reference
CASES = {"room": (1.25, 0.0625), "angled_boxes": (1.0, 0.0625), "cornell_box": (0.15, 0.01),
         "two_boxes": (1.0, 0.125)}
QUICK_CASES = {"room": (1.25, 0.5), "angled_boxes": (1.0, 0.25), "two_boxes": (1.0, 0.125)}
EPS = (1e-3, 1e-4, 3e-5, 1e-5, 3e-6)
QUICK_EPS = (1e-3, 1e-4)
LEAVES_EPS = (1e-3, 1e-4, 3e-5)             # receive="leaves": more links a leaf
QUICK_LEAVES_EPS = (1e-3,)
RMS_THRESHOLDS = (1.4e-3, 7e-4)             # adaptive rms: the series to compare with
QUICK_RMS_THRESHOLDS = (2e-3,)
SCALING_CASE = ("room", 1.25)               # scene, patch size
SCALING_EPS = (1e-2, 3e-3, 1e-3, 3e-4, 1e-4, 3e-5, 1e-5)
QUICK_SCALING_EPS = (1e-2, 1e-3)
SCALING_MIN_AREA = 1e-7                     # of the total area: eps, not the floor, sizes leaves
SCALING_MAX_ELEMENTS = 2_000_000
# the shadows table: scene: (patch size, eps), hierarchical with the defaults otherwise
SHADOW_CASES = {"room": (1.25, 1e-4), "angled_boxes": (1.0, 1e-4)}
QUICK_SHADOW_CASES = {"two_boxes": (1.0, 1e-3)}
SCALING_MAX_LINKS = 20_000_000
REFERENCE_ORDER = 4                         # the reference's exact factors: area means
FULL_LIMIT = 8000                           # elements a full reference solves (0.5 GB matrix)
FIT_FROM = 1000                             # leaves: the runs the exponents are fitted over
TARGET = 0.02                               # flat RMS: the accuracy the summary line asks for
ERRORS = ("flat rms", "flat max", "gouraud rms", "unclipped flat rms")


def bench_hierarchical(quick=False, out="prosim-bench/hierarchical", cases=None,
                       eps_values=None, force: bool = False, thresholds=None,
                       scaling_eps=None, scaling_case=None, leaves_eps=None,
                       shadow_cases=None) -> list[dict]:
    """Prints the tables and writes a picture per scene into ``out``; returns a dict per run.

    Parameters
    ----------
    quick : bool
        Smaller cases, fewer runs and hemicube 16 (also under ``PROSIM_QUICK=1``).
    out : str or Path
        Where the pictures go; earlier pictures there are refused (before any work) unless
        ``force``.
    cases : dict, optional
        {scene: (patch size, reference element size)}; default :data:`CASES` (quick:
        :data:`QUICK_CASES`).
    eps_values : sequence of float, optional
        The hierarchical runs per scene; default :data:`EPS` (quick: :data:`QUICK_EPS`).
    leaves_eps : sequence of float, optional
        The runs with ``receive="leaves"`` (every link moved down to leaf receivers: exact
        factors per leaf, more links); default :data:`LEAVES_EPS` (quick:
        :data:`QUICK_LEAVES_EPS`); ``()``: none.
    force : bool
        Overwrite earlier pictures.
    thresholds : sequence of float, optional
        The adaptive ``rms`` runs per scene; default :data:`RMS_THRESHOLDS` (quick:
        :data:`QUICK_RMS_THRESHOLDS`); ``()``: none.
    scaling_eps : sequence of float, optional
        The runs of the cost-against-size table; default :data:`SCALING_EPS` (quick:
        :data:`QUICK_SCALING_EPS`); ``()`` skips it.
    scaling_case : (str, float), optional
        Its scene and patch size; default :data:`SCALING_CASE`.
    shadow_cases : dict, optional
        {scene: (patch size, eps)} of the shadows table (lit, penumbra and umbra leaves
        and their sizes, and a picture of each mesh); default :data:`SHADOW_CASES`
        (quick: :data:`QUICK_SHADOW_CASES`); ``{}`` skips it.

    Returns
    -------
    list of dict
        One per run: ``section`` ("accuracy", "summary", "scaling" or "shadows"),
        ``scene``, ``mesh``
        and the figures printed (errors None, with ``error unavailable`` saying why, where
        the run's leaves do not nest in the reference).
    """
    quick = quick or quick_mode()
    method = get_method("hemicube", resolution=16 if quick else 32)
    out = Path(out)
    if cases is None:
        cases = QUICK_CASES if quick else CASES
    if eps_values is None:
        eps_values = QUICK_EPS if quick else EPS
    if leaves_eps is None:
        leaves_eps = QUICK_LEAVES_EPS if quick else LEAVES_EPS
    if thresholds is None:
        thresholds = QUICK_RMS_THRESHOLDS if quick else RMS_THRESHOLDS
    if scaling_eps is None:
        scaling_eps = QUICK_SCALING_EPS if quick else SCALING_EPS
    scaling_case = SCALING_CASE if scaling_case is None else scaling_case
    if shadow_cases is None:
        shadow_cases = QUICK_SHADOW_CASES if quick else SHADOW_CASES
    refuse_earlier_pictures(out, cases, force, shadow_cases=shadow_cases)
    out.mkdir(parents=True, exist_ok=True)
    print(f"prosim bench hierarchical: hemicube {method.resolution}, {os.cpu_count()} cores; "
          f"pictures in {out}/", flush=True)
    records = []
    loaded = {}

    def coarse_patches(scene_name, base):
        if (scene_name, base) not in loaded:
            loaded[scene_name, base] = make_patches(load_scene(scene_name), max_edge=base)
        return loaded[scene_name, base]

    for scene_name, (base, fine) in cases.items():
        records += _accuracy(scene_name, base, fine, coarse_patches(scene_name, base), method,
                             eps_values, thresholds, out, leaves_eps)
    if len(scaling_eps):
        scene_name, base = scaling_case
        records += _scaling(scene_name, coarse_patches(scene_name, base), scaling_eps)
    if len(shadow_cases):
        print(f"\nshadows: leaves by their direct visibility of the emitters (lit >= {LIT}, "
              f"umbra <= {UMBRA}, penumbra between; {SHADOW_ORDER} x {SHADOW_ORDER} points "
              "per emitting patch), hierarchical with default min_area", flush=True)
        print(f"{'scene':14s} {'eps':>7s} {'leaves':>7s} {'lit':>6s} {'penumbra':>8s} "
              f"{'umbra':>6s} {'median area: lit':>17s} {'penumbra':>9s} {'umbra':>9s} "
              f"{'lit/penumbra':>12s}", flush=True)
    for scene_name, (base, eps) in shadow_cases.items():
        records.append({**_shadows(scene_name, coarse_patches(scene_name, base), eps, out),
                        "patch size": base})
    return records


def _shadows(scene_name, patches, eps, out) -> dict:
    """One line of the shadows table and its picture: the leaves coloured by their direct
    visibility of the emitters, with their edges."""
    solved = hierarchical_solve(patches, eps=eps)
    leaves = solved.solution.patches
    mesh = shadow_mesh(leaves, patches)
    lit, penumbra, umbra = (mesh[name] for name in CLASSES)
    ratio = lit["median area"] / penumbra["median area"] if penumbra["leaves"] else math.nan
    print(f"{scene_name:14s} {eps:7.0e} {leaves.n:7d} {lit['leaves']:6d} "
          f"{penumbra['leaves']:8d} {umbra['leaves']:6d} {lit['median area']:17.3g} "
          f"{penumbra['median area']:9.3g} {umbra['median area']:9.3g} {ratio:12.1f}",
          flush=True)
    path = _shadow_picture(out, scene_name)
    render(solved.solution, filename=path, shading="flat", wireframe=True, size=(800, 600),
           quantity=np.nan_to_num(mesh["visibility"], nan=0.0), clim=(0.0, 1.0),
           label="direct visibility\nof the emitters")
    print(f"  {path}", flush=True)
    return {"section": "shadows", "scene": scene_name, "mesh": f"hierarchical eps={eps:g}",
            "parameter": eps, "leaves": leaves.n, "links": solved.figures["links"],
            **{f"{name} leaves": mesh[name]["leaves"] for name in CLASSES},
            **{f"{name} median area": mesh[name]["median area"] for name in CLASSES},
            "lit/penumbra median area": ratio}


def shadows_table(records: list[dict], seconds: float) -> str:
    """The README's shadows table (:mod:`prosim.bench.readme`) of a run's "shadows" records:
    a row per scene, its leaves classed lit, penumbra and umbra, and their median areas."""

    rows = [r for r in records if r["section"] == "shadows"]
    lines = [caption(f"`prosim bench hierarchical`, its shadows section: {minutes(seconds)} "
                     f"here, {os.cpu_count()} cores, one run; hierarchical with the default "
                     "min_area; lit at a direct visibility of the emitters of "
                     f"{LIT} or more, umbra at {UMBRA} or less:"), "",
             "| scene | eps | leaves | lit | penumbra | umbra | median area: lit | penumbra "
             "| umbra |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        eps = _eps(r["parameter"])
        counts = " | ".join(thousands(r[f"{name} leaves"]) for name in CLASSES)
        areas = " | ".join(f"{r[f'{name} median area']:.3g}" for name in CLASSES)
        lines.append(f"| `{r['scene']}` (h={float(r['patch size'])}) | {eps} | "
                     f"{thousands(r['leaves'])} | {counts} | {areas} |")
    ratios = [1 / r["lit/penumbra median area"] for r in rows if r["penumbra leaves"]]
    if ratios:
        lines += ["", caption(f"The median leaf in a penumbra is {min(ratios):.2g} to "
                              f"{max(ratios):.2g} times the median lit leaf's area.")]
    return "\n".join(lines) + "\n"


def _eps(value: float) -> str:
    """1e-4, 3e-6, 1.4e-3: an eps or a threshold as the README writes it."""
    mantissa, exponent = f"{value:e}".split("e")
    return f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"


def scaling_table(records: list[dict], seconds: float) -> str:
    """The README's cost-against-size table (:mod:`prosim.bench.readme`) of a run's
    "scaling" records, and what it says: the fitted exponents, the local ones between the
    last runs, the largest run."""

    runs = [r for r in records if r["section"] == "scaling" and r["mesh"] != "fit"]
    fit = next((r for r in records if r["section"] == "scaling" and r["mesh"] == "fit"), None)
    lines = [caption(f"`prosim bench hierarchical`, its cost-against-size section: "
                     f"{minutes(seconds)} here, {os.cpu_count()} cores, one run, each size in "
                     f"a process of its own; `{runs[0]['scene']}`, leaves down to "
                     f"{_eps(SCALING_MIN_AREA)} of the total area:"), "",
             "| eps | leaves | links | links with a cluster | s | memory peak, MiB | "
             "dense matrix, GiB |", "|---|---|---|---|---|---|---|"]
    for r in runs:
        lines.append(f"| {_eps(r['parameter'])} | {thousands(r['leaves'])} | "
                     f"{thousands(r['links'])} | {thousands(r['cluster links'])} | "
                     f"{r['seconds']:.1f} | {thousands(round(r['memory peak MiB']))} | "
                     f"{r['dense matrix GiB']:.3g} |")
    said = []
    if fit is not None:
        said.append(f"Over the {fit['runs']} runs of {thousands(FIT_FROM)} leaves or more, "
                    f"links grow as leaves^{fit['links exponent']:.2f} and seconds as "
                    f"leaves^{fit['seconds exponent']:.2f}; the dense matrix as leaves^2.")
    last = runs[-3:]
    if len(last) >= 2:
        def local(key):
            slopes = [math.log(b[key] / a[key]) / math.log(b["leaves"] / a["leaves"])
                      for a, b in zip(last, last[1:]) if b["leaves"] > a["leaves"]]
            return f"{min(slopes):.1f} to {max(slopes):.1f}" if slopes else "n/a"
        said.append(f"Between the last {len(last)} runs links grow as leaves^{local('links')} "
                    f"and seconds as leaves^{local('seconds')}.")
    big = runs[-1]
    said.append(f"The largest run, {thousands(big['leaves'])} leaves, took "
                f"{minutes(big['seconds'])} and {big['memory peak MiB'] / 1024:.1f} GiB at "
                "its peak.")
    return "\n".join(lines) + "\n\n" + caption(" ".join(said)) + "\n"


def _accuracy_label(record: dict) -> str:
    """A run's name as the README's accuracy tables write it."""
    mesh, value = record["mesh"], record["parameter"]
    if mesh.startswith("uniform"):
        return f"{mesh}, substructured"
    if mesh.startswith("adaptive rms"):
        return f"adaptive `rms` t={_eps(value)}"
    if mesh.startswith("hier. leaves"):
        return f"hierarchical `receive=\"leaves\"` eps={_eps(value)}"
    if mesh.startswith("hierarchical"):
        return f"hierarchical eps={_eps(value)}"
    return mesh


def accuracy_table(records: list[dict], seconds: float) -> str:
    """The README's accuracy table of one scene (:mod:`prosim.bench.readme`): its reference,
    then a row per run (leaves, links, seconds, flat and Gouraud RMS), and the reference's
    own error from the full (else uniform) meshes' observed order."""

    reference = next(r for r in records if r["section"] == "accuracy" and r["mesh"] ==
                     "reference")
    runs = [r for r in records if r["section"] == "accuracy" and r["mesh"] != "reference"]
    how = "the full solve (`direct` on `nishita`)" if reference["full"] else \
        "substructuring (hemicube 32)"
    lines = [caption(f"`prosim bench hierarchical`, its accuracy section on "
                     f"`{reference['scene']}`: {minutes(seconds)} here, {os.cpu_count()} cores, "
                     f"one run; the reference: {how} on {thousands(reference['leaves'])} "
                     f"elements, {reference['seconds']:.1f} s, "
                     f"{thousands(round(reference['memory peak MiB']))} MiB at its peak:"), "",
             "| mesh | leaves | links | s | flat RMS | Gouraud RMS |", "|---|---|---|---|---|---|"]
    for r in runs:
        errors = " | ".join("n/a" if r[k] is None else f"{r[k]:.3f}"
                            for k in ("flat rms", "gouraud rms"))
        links = "-" if r["links"] is None else thousands(r["links"])
        lines.append(f"| {_accuracy_label(r)} | {thousands(r['leaves'])} | {links} | "
                     f"{r['seconds']:.2f} | {errors} |")
    meshes = [r for r in runs if r["mesh"].startswith("full")] or \
        [r for r in runs if r["mesh"].startswith("uniform")]
    flat = [r["flat rms"] for r in meshes[:2]]
    if len(flat) == 2 and None not in flat and flat[0] > flat[1] > 0:
        order = math.log2(flat[0] / flat[1])
        lines += ["", caption(f"The reference's own flat RMS error, from the "
                              f"{meshes[0]['mesh'].split()[0]} meshes' observed order "
                              f"({order:.2f}), is about {flat[1] / (2 ** order - 1):.3f}.")]
    return "\n".join(lines) + "\n"


def _mib(nbytes):
    return math.nan if nbytes is None else nbytes / 2 ** 20


def _cell(value, width, digits):
    return f"{'n/a':>{width}s}" if value is None else f"{value:{width}.{digits}f}"


def _accuracy(scene_name, base, fine, patches, method, eps_values, thresholds, out,
              leaves_eps=()):
    """The accuracy table of one scene, its summary line and its picture."""
    root = Hierarchy.of(patches)
    print(f"\n{scene_name}: {patches.n} patches of edge <= {base:g}; reference: elements of "
          f"edge <= {fine:g} ...", flush=True)
    reference_tree = root.until(fine)
    full = len(reference_tree.leaves) <= FULL_LIMIT
    if full:
        reference, seconds, memory = measured(lambda: full_solve(reference_tree))
    else:
        reference, seconds, memory = measured(lambda: substructure(
            reference_tree, method, progress=True,
            exact_order=REFERENCE_ORDER).element_solution.radiosity)
    how = "full (direct on nishita)" if full else f"substructured ({method.name} " \
        f"{method.resolution}; more than {FULL_LIMIT} elements for a full solve)"
    print(f"{scene_name}: reference {len(reference_tree.leaves)} elements, {how}, "
          f"{seconds:.1f} s, memory peak {_mib(memory):.0f} MiB; hierarchical min_area "
          f"(2 fine)^2 = {(2 * fine) ** 2:g}", flush=True)
    white = KEY / auto_exposure(reference_tree.elements(), reference)
    records = [{"section": "accuracy", "scene": scene_name, "mesh": "reference",
                "leaves": len(reference_tree.leaves), "seconds": seconds,
                "memory peak MiB": _mib(memory), "full": full}]

    def errors(tree, radiosity):
        """(flat RMS, flat max, Gouraud RMS, unclipped flat RMS), or Nones and why"""
        try:
            flat = mesh_error(tree, radiosity, reference_tree, reference, "flat", white)
            gouraud = mesh_error(tree, radiosity, reference_tree, reference, "gouraud", white)
        except MeshError as exc:
            return (None, None, None, None), str(exc)
        unclipped = mesh_error(tree, radiosity, reference_tree, reference, "flat")
        return (*flat, gouraud[0], unclipped[0]), None

    print(f"{'mesh':24s} {'leaves':>8s} {'links':>9s} {'cl links':>8s} {'seconds':>8s} "
          f"{'MiB':>7s} {'flat rms':>9s} {'max':>7s} {'gouraud rms':>11s} {'unclipped':>9s}"
          "  stopped", flush=True)

    def line(label, parameter, tree, radiosity, seconds, memory, links=None, clinks=None,
             extra=""):
        found, why = errors(tree, radiosity)
        record = {"section": "accuracy", "scene": scene_name, "mesh": label,
                  "parameter": parameter, "leaves": len(tree.leaves), "links": links,
                  "cluster links": clinks, "seconds": seconds, "memory peak MiB": _mib(memory),
                  **dict(zip(ERRORS, found))}
        if why is not None:
            record["error unavailable"] = why
            extra += f"  (errors n/a: {why})"
        records.append(record)
        print(f"{label:24s} {len(tree.leaves):8d} "
              f"{'-' if links is None else links:>9} {'-' if clinks is None else clinks:>8} "
              f"{seconds:8.2f} {_mib(memory):7.0f} {_cell(found[0], 9, 4)} "
              f"{_cell(found[1], 7, 3)} {_cell(found[2], 11, 4)} {_cell(found[3], 9, 4)}"
              f"{extra}", flush=True)
        return record

    uniform, whole = [], []
    for h in (4 * fine, 2 * fine):
        tree = root.until(h)
        solved, seconds, memory = measured(lambda: substructure(tree, method).element_solution)
        uniform.append(line(f"uniform h={h:g}", h, tree, solved.radiosity, seconds, memory))
        if full:
            solved, seconds, memory = measured(lambda: full_solve(tree))
            whole.append(line(f"full h={h:g}", h, tree, solved, seconds, memory))
    adaptive = []
    for threshold in thresholds:
        refined, seconds, memory = measured(lambda: refine(
            patches, method, threshold=threshold, max_depth=64, min_edge=2 * fine,
            criterion="rms"))
        adaptive.append(line(f"adaptive rms t={threshold:g}", threshold, refined.hierarchy,
                             refined.result.element_solution.radiosity, seconds, memory,
                             extra=f"  ({len(refined.rounds)} rounds)"))
    runs = []
    for receive, values in (("nodes", eps_values), ("leaves", leaves_eps)):
        for eps in values:
            solved, seconds, memory = measured(lambda: hierarchical_solve(
                patches, eps=eps, min_area=(2 * fine) ** 2, receive=receive))
            figures = solved.figures
            label = "hierarchical" if receive == "nodes" else "hier. leaves"
            runs.append((line(f"{label} eps={eps:g}", eps, solved.hierarchy,
                              solved.solution.radiosity, seconds, memory, figures["links"],
                              figures["cluster_links"], f"  {figures['stopped']}"), solved))

    flat = [u["flat rms"] for u in (whole or uniform)]
    if None not in flat and flat[0] > flat[1] > 0:
        order = math.log2(flat[0] / flat[1])
        print(f"reference: observed order p = {order:.2f} (flat RMS, "
              f"{'full' if whole else 'uniform'} h={4 * fine:g} "
              f"and {2 * fine:g}); its own flat RMS error is about "
              f"{flat[1] / (2 ** order - 1):.4f}", flush=True)
    else:
        print(f"reference: no observed order (flat RMS {flat} does not fall from "
              f"h={4 * fine:g} to {2 * fine:g})", flush=True)
    records.append(_summary(scene_name, [run for run, _ in runs], adaptive))
    measured_runs = [(run, solved) for run, solved in runs if run["flat rms"] is not None]
    if measured_runs:
        best, solved = min(measured_runs, key=lambda pair: pair[0]["flat rms"])
        path = _picture(out, scene_name)
        render(solved.solution, filename=path, shading="flat", wireframe=True, size=(800, 600))
        print(f"  {path}: {best['mesh']}, {best['leaves']} leaves, flat rms "
              f"{best['flat rms']:.4f}", flush=True)
    else:
        print(f"  no picture: no hierarchical run of {scene_name} could be measured", flush=True)
    return records


def full_solve(tree: Hierarchy) -> np.ndarray:
    """(m, 3) float: the full radiosity system on ``tree``'s leaves, every element shooting
    and receiving: ``direct`` on ``nishita`` factors (exact shadows)."""
    elements = tree.elements()
    return solve(elements, form_factors(elements, "nishita"), "direct").radiosity


def _summary(scene_name, runs, adaptive) -> dict:
    """The fastest hierarchical run within :data:`TARGET` flat RMS, against the adaptive
    run of nearest flat RMS; printed, and returned as a record."""
    record = {"section": "summary", "scene": scene_name, "mesh": None, "target": TARGET}
    within = [run for run in runs if run["flat rms"] is not None and run["flat rms"] <= TARGET]
    if not within:
        print(f"{scene_name}: no hierarchical run reached {TARGET:.0%} flat RMS", flush=True)
        return record
    fastest = min(within, key=lambda run: run["seconds"])
    record.update(mesh=fastest["mesh"], seconds=fastest["seconds"], leaves=fastest["leaves"],
                  **{"flat rms": fastest["flat rms"]})
    text = (f"{scene_name}: fastest within {TARGET:.0%} flat RMS: {fastest['mesh']}, "
            f"{fastest['seconds']:.2f} s, {fastest['leaves']} leaves, flat rms "
            f"{fastest['flat rms']:.4f}")
    known = [a for a in adaptive if a["flat rms"] is not None and a["flat rms"] > 0]
    if known and fastest["flat rms"] > 0:
        nearest = min(known, key=lambda a: abs(math.log(a["flat rms"] / fastest["flat rms"])))
        record.update({"adaptive": nearest["mesh"], "adaptive flat rms": nearest["flat rms"],
                       "seconds ratio": fastest["seconds"] / nearest["seconds"],
                       "leaves ratio": fastest["leaves"] / nearest["leaves"]})
        text += (f"; against {nearest['mesh']} (flat rms {nearest['flat rms']:.4f}): "
                 f"{record['seconds ratio']:.2f}x its seconds, "
                 f"{record['leaves ratio']:.2f}x its leaves")
    else:
        text += "; no adaptive rms run to compare with"
    print(text, flush=True)
    return record


def _scaling(scene_name, patches, eps_values) -> list[dict]:
    """Cost against size: hierarchical at falling eps, min_area SCALING_MIN_AREA of the
    total; fitted exponents."""
    min_area = SCALING_MIN_AREA * float(patches.areas.sum())
    print(f"\ncost against size: {scene_name}, {patches.n} patches, hierarchical with "
          f"min_area {SCALING_MIN_AREA:g} of the total area ({min_area:.3g}), up to "
          f"{SCALING_MAX_ELEMENTS} leaves and {SCALING_MAX_LINKS} links", flush=True)
    print(f"{'eps':>8s} {'leaves':>9s} {'links':>10s} {'cl links':>9s} {'seconds':>8s} "
          f"{'MiB':>7s} {'dense GiB':>10s}  stopped", flush=True)
    records = []
    for eps in eps_values:
        figures, seconds, memory = in_fresh_process(_scaling_run, patches, eps, min_area)
        leaves = figures["leaves"]
        dense = 8 * leaves ** 2 / 2 ** 30
        records.append({"section": "scaling", "scene": scene_name, "mesh": f"eps={eps:g}",
                        "parameter": eps, "leaves": leaves, "links": figures["links"],
                        "cluster links": figures["cluster_links"], "seconds": seconds,
                        "memory peak MiB": _mib(memory), "dense matrix GiB": dense,
                        "stopped": figures["stopped"]})
        print(f"{eps:8.0e} {leaves:9d} {figures['links']:10d} {figures['cluster_links']:9d} "
              f"{seconds:8.2f} {_mib(memory):7.0f} {dense:10.3f}  {figures['stopped']}",
              flush=True)
    fitted = [r for r in records if r["leaves"] >= FIT_FROM]
    if len({r["leaves"] for r in fitted}) >= 2:
        x = np.log([r["leaves"] for r in fitted])
        links = np.polyfit(x, np.log([r["links"] for r in fitted]), 1)[0]
        seconds = np.polyfit(x, np.log([r["seconds"] for r in fitted]), 1)[0]
        print(f"exponents over the {len(fitted)} runs of >= {FIT_FROM} leaves: links ~ "
              f"leaves^{links:.2f}, seconds ~ leaves^{seconds:.2f} (the dense matrix: "
              f"leaves^2)", flush=True)
        records.append({"section": "scaling", "scene": scene_name, "mesh": "fit",
                        "runs": len(fitted), "links exponent": float(links),
                        "seconds exponent": float(seconds)})
    else:
        print(f"exponents: fewer than two runs of >= {FIT_FROM} leaves (of different sizes) "
              "to fit", flush=True)
    return records


def _scaling_run(patches, eps, min_area) -> tuple[dict, float, int | None]:
    """One size of the cost-against-size table, run in a process of its own: the solve's
    figures, seconds and memory peak. In one process after the others, the memory an
    earlier size freed but the allocator kept hid most of the next one's rise (room eps
    1e-6 read 6 510 MiB there, against 7 139 MiB measured alone)."""
    solved, seconds, memory = measured(lambda: hierarchical_solve(
        patches, eps=eps, min_area=min_area, max_elements=SCALING_MAX_ELEMENTS,
        max_links=SCALING_MAX_LINKS))
    return dict(solved.figures), seconds, memory


def refuse_earlier_pictures(out, cases=None, force: bool = False, quick: bool = False,
                            shadow_cases=None) -> None:
    """A ProsimError, before any work, if a picture the bench would write is in ``out`` and
    ``force`` is not set."""
    quick = quick or quick_mode()
    if cases is None:
        cases = QUICK_CASES if quick else CASES
    if shadow_cases is None:
        shadow_cases = QUICK_SHADOW_CASES if quick else SHADOW_CASES
    pictures = [_picture(Path(out), name) for name in cases] + \
        [_shadow_picture(Path(out), name) for name in shadow_cases]
    for picture in pictures:
        refuse_overwrite(picture, force, "an earlier bench's picture", "give another --out")


def _picture(out: Path, scene_name: str) -> Path:
    return out / f"{scene_name}_hierarchical_mesh.png"


def _shadow_picture(out: Path, scene_name: str) -> Path:
    return out / f"{scene_name}_hierarchical_shadows.png"
