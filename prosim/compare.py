"""``prosim compare SCENE``: the speed/accuracy trade of every method and solver, measured.

Two sweeps on one scene's patches, each against a reference:

- **form factors**: every registered method at each of its knob settings (its
  ``compare_settings``: :func:`form_factor_settings`), its matrix solved exactly (``direct``
  up to ``DIRECT_LIMIT`` patches, else to a residual of 1e-10, which adds nothing visible).
  Time: the matrix's seconds. Error: of the radiosity, against the reference solution.
- **hierarchical** (in the form-factor sweep, as it answers the same question): hierarchical
  radiosity with clustering (:mod:`prosim.hierarchical`) at each of ``HIERARCHICAL_EPS``,
  its patches never split (``min_area`` the largest patch's), so it solves the same patch
  system the reference does, with links instead of a matrix. Time: the whole solve (links,
  shadow rays and sweeps). Split patches would approach the patches' true area means,
  which the reference's one radiosity per patch is not: that is ``prosim bench
  hierarchical``'s measure.
- **solvers**: every solver at each of its ``compare_tolerances``, on the default method's
  matrix. Time: the solve's seconds (after a first solve that compiles the jax kernels).
  Error: against ``direct`` on the same matrix (the solver's own error). Every solver solves
  that matrix's system, reciprocal or not: ``progressive`` shoots its columns.

Errors are luminance differences per patch over the luminance that the reference's
exposure shows near white (as :func:`prosim.render.comparison` maps them): area-weighted
RMS and max. The **reference** is ``raycast`` (exact where nothing blocks; where something
does, an unbiased visible fraction) with ``REFERENCE_SAMPLES`` ray pairs per patch pair,
averaged over two seeds; half the RMS difference of the two seeds' solutions estimates its
own error, and errors below it are not told apart.

A point is on the **Pareto front** when no other point of its sweep is both faster and
more accurate (RMS). Writes ``table.md``, ``results.json`` and ``pareto.png`` (error against
seconds, the front drawn, each method's default a star).
"""
from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np

from .errors import ProsimError
from .files import FolderClaim, replacing, write_text
from .formfactors import METHODS, form_factors, get_method
from .hierarchical import solve as hierarchical_solve
from .patches import make_patches
from .photometry import luminance_error
from .quick import quick as quick_mode
from .records import FormFactors
from .render.plots import pyplot
from .report import to_json
from .scene.loader import load_scene
from .solvers import SOLVERS, SolverError, choose, exact_solution, solve
from .solvers.base import make_problem


def form_factor_settings(quick: bool = False) -> list[tuple[str, dict]]:
    """(method, knobs) the form-factor sweep measures, in order: every registered method at
    each of its ``compare_settings`` (``compare_quick_settings`` when ``quick``)."""
    return [(name, dict(knobs)) for name, cls in METHODS.items()
            for knobs in (cls.compare_quick_settings if quick else cls.compare_settings)]


REFERENCE_SAMPLES, QUICK_REFERENCE_SAMPLES = 64, 16
HIERARCHICAL_EPS, QUICK_HIERARCHICAL_EPS = (1e-2, 1e-3, 1e-4), (1e-2, 1e-3)
WARM_UP_TOL = 1e-3      # a first solve to this, untimed, compiles a solver's jax kernels


@dataclasses.dataclass(frozen=True)
class Trial:
    """One point of a sweep: a method with knobs (``sweep="form factors"``) or a solver at a
    tolerance (``sweep="solvers"``); its seconds and its radiosity's error (``rms``,
    ``largest``, ``pictured``: the RMS with luminance clipped at the picture's white; nan
    where it gave no solution, with the reason in ``note``)."""
    sweep: str
    name: str
    knobs: dict
    seconds: float
    rms: float
    largest: float
    pictured: float
    default: bool
    note: str = ""
    front: bool = False

    @property
    def label(self) -> str:
        return f"{self.name} {', '.join(f'{k}={v}' for k, v in self.knobs.items())}".strip()


def pareto_front(seconds: np.ndarray, errors: np.ndarray) -> np.ndarray:
    """(k,) bool: the points that no other point beats in both time and error (nan errors
    are never on the front)."""
    seconds, errors = np.asarray(seconds, float), np.asarray(errors, float)
    valid = np.isfinite(errors)
    front = np.zeros(len(seconds), bool)
    for k in np.flatnonzero(valid):
        beaten = valid & (seconds <= seconds[k]) & (errors <= errors[k]) & \
            ((seconds < seconds[k]) | (errors < errors[k]))
        front[k] = not beaten.any()
    return front


def compare(scene_name, out=None, patch_size: float | None = None, params=None,
            quick: bool | None = None, force: bool = False, progress: bool = True) -> dict:
    """Run both sweeps on a scene and write the table, the JSON and the plot into ``out``.

    Parameters
    ----------
    scene_name : str or Path
        A scene name or a .py / .toml file.
    out : str or Path, optional
        Default ``prosim-out/compare-<scene>``; an earlier comparison there is an error unless
        ``force``.
    quick : bool, optional
        Fewer, cheaper settings and a lighter reference (default: PROSIM_QUICK=1).

    Returns
    -------
    dict
        ``trials`` (list of Trial), ``reference`` (its description and own error),
        ``patches`` (count), ``files`` (name -> Path).
    """
    quick = quick_mode() if quick is None else quick
    stem = Path(str(scene_name)).stem
    out = Path(out) if out is not None else Path("prosim-out") / f"compare-{stem}"
    files = {name: out / name for name in ("table.md", "results.json", "pareto.png")}
    with FolderClaim(out):          # one comparison at a time writes here
        earlier = [name for name, path in files.items() if path.exists()]
        if earlier and not force:
            raise ProsimError(f"{out} already holds a comparison ({', '.join(earlier)}); give "
                              "another --out, or --force to overwrite it")
        say = print if progress else (lambda *a, **k: None)
        scene = load_scene(scene_name, **dict(params or {}))
        patches = make_patches(scene, max_edge=patch_size)
        say(f"compare {scene.name}: {patches.n} patches", flush=True)
        reference, own_error, about = _reference(patches, quick, say)
        trials = _form_factor_sweep(patches, reference, form_factor_settings(quick), say)
        trials += _hierarchical_sweep(patches, reference,
                                      QUICK_HIERARCHICAL_EPS if quick else HIERARCHICAL_EPS, say)
        solver_trials, footnote = _solver_sweep(patches, say)
        trials = _with_fronts(trials + solver_trials)
        summary = {"scene": scene.name, "patches": patches.n,
                   "reference": {"about": about, "own_rms_error": own_error},
                   "trials": [dataclasses.asdict(t) for t in trials], "footnote": footnote}
        write_text(files["results.json"], to_json(summary))
        write_text(files["table.md"],
                   _table(scene.name, patches.n, about, own_error, trials, footnote))
        _plot(trials, own_error, f"{scene.name}, {patches.n} patches", files["pareto.png"])
        say(f"wrote {out}/: {', '.join(files)}")
    return {"trials": trials, "reference": summary["reference"], "patches": patches.n,
            "files": files}


def _reference(patches, quick, say):
    """The reference solution (raycast, two seeds averaged), its own RMS error estimate, and
    its description."""
    samples = QUICK_REFERENCE_SAMPLES if quick else REFERENCE_SAMPLES
    start = time.perf_counter()
    a, b = (form_factors(patches, "raycast", samples=samples, seed=seed) for seed in (101, 102))
    mean = FormFactors(0.5 * (a.matrix + b.matrix), patches.areas, "raycast", a.parameters,
                       back=None if a.back is None else 0.5 * (a.back + b.back))
    reference = exact_solution(patches, mean)
    # the mean of two independent estimates errs by about half their difference
    own_error = 0.5 * luminance_error(exact_solution(patches, a).radiosity,
                                      exact_solution(patches, b))[0]
    about = (f"raycast, {samples} ray pairs per patch pair, the mean of seeds 101 and 102 "
             f"({time.perf_counter() - start:.0f} s)")
    say(f"reference: {about}; its own RMS error about {own_error:.1e}", flush=True)
    return reference, own_error, about


def _form_factor_sweep(patches, reference, settings, say):
    say(f"{'form factors':40s} {'seconds':>8s} {'RMS':>9s} {'max':>9s} {'pictured':>9s}",
        flush=True)
    trials = []
    for name, knobs in settings:
        default = get_method(name)
        start = time.perf_counter()
        F = form_factors(patches, name, **knobs)
        seconds = time.perf_counter() - start
        note = "" if default.handles_occlusion else "ignores occlusion"
        try:
            errors = luminance_error(exact_solution(patches, F).radiosity, reference)
        except ProsimError as exc:   # ignoring occlusion, rows may sum past 1 / rho
            errors = (float("nan"),) * 3
            note = f"no solution: {exc}"
        rms, largest, _ = errors
        trial = Trial("form factors", name, dict(knobs), seconds, *errors,
                      get_method(name, **knobs) == default, note)
        trials.append(trial)
        say(f"{trial.label:40s} {seconds:8.2f} {rms:9.2e} {largest:9.2e} "
            f"{trial.pictured:9.2e} {note}", flush=True)
    return trials


def _hierarchical_sweep(patches, reference, eps_values, say):
    """Trials of hierarchical radiosity over the patches (none split) at each eps."""
    trials = []
    largest_patch = float(patches.areas.max())
    for eps in eps_values:
        start = time.perf_counter()
        try:
            result = hierarchical_solve(patches, eps=eps, min_area=largest_patch)
        except SolverError as exc:          # e.g. solid walls that transmit
            trials.append(Trial("form factors", "hierarchical", {"eps": eps},
                                time.perf_counter() - start, *(float("nan"),) * 3, False,
                                f"no solution: {exc}"))
            continue
        seconds = time.perf_counter() - start
        errors = luminance_error(result.patch_radiosity, reference)
        f = result.figures
        note = f"{f['links']} links ({f['cluster_links']} with clusters), patches not split"
        trial = Trial("form factors", "hierarchical", {"eps": eps}, seconds, *errors, False,
                      note)
        trials.append(trial)
        say(f"{trial.label:40s} {seconds:8.2f} {trial.rms:9.2e} {trial.largest:9.2e} "
            f"{trial.pictured:9.2e} {note}", flush=True)
    return trials


def _solver_sweep(patches, say):
    F = form_factors(patches)
    exact = solve(patches, F, "direct")
    # progressive shoots the stored matrix's columns F_*i: F's own system, reciprocal or not
    # (only its rows on demand, with no matrix, take F_ji = A_i F_ij / A_j), so direct on F
    # is every solver's measure and there is no other system to footnote
    auto = choose(make_problem(patches, F))[0]
    say(f"\n{'solvers (default form factors)':40s} {'seconds':>8s} {'RMS':>9s} {'max':>9s} "
        f"{'pictured':>9s} steps", flush=True)
    footnote = ""
    trials = []
    for name in SOLVERS:
        tolerances = SOLVERS[name].compare_tolerances
        if name != "direct":     # compile its jax kernels first (a few steps; not counted)
            solve(patches, F, name, tol=WARM_UP_TOL, max_steps=10_000_000)
        for tol in tolerances:
            knobs = {} if tol is None else {"tol": tol}
            start = time.perf_counter()
            try:
                solution = solve(patches, F, name, max_steps=10_000_000, **knobs)
            except SolverError as exc:
                trials.append(Trial("solvers", name, knobs, time.perf_counter() - start,
                                    *(float("nan"),) * 3, False, f"no solution: {exc}"))
                continue
            seconds = time.perf_counter() - start
            errors = luminance_error(solution.radiosity, exact)
            rms, largest, _ = errors
            default = name == auto and (tol is None or tol == 1e-6)
            note = f"{solution.steps} steps" + (" (auto's pick)" if default else "")
            trial = Trial("solvers", name, knobs, seconds, *errors, default, note)
            trials.append(trial)
            say(f"{trial.label:40s} {seconds:8.2f} {rms:9.2e} {largest:9.2e} "
                f"{trial.pictured:9.2e} {trial.note}", flush=True)
    return trials, footnote


def _with_fronts(trials):
    out = []
    for sweep in ("form factors", "solvers"):
        group = [t for t in trials if t.sweep == sweep]
        front = pareto_front([t.seconds for t in group], [t.rms for t in group])
        out += [dataclasses.replace(t, front=bool(f)) for t, f in zip(group, front)]
    return out


def _table(scene, n, about, own_error, trials, footnote="") -> str:
    lines = [f"# {scene}: speed against accuracy ({n} patches)", "",
             f"Reference: {about}; its own RMS error is about {own_error:.1e}. Errors: "
             "|L - L_ref| / L_white per patch (area-weighted RMS, and max; as pictured: both "
             "luminances clipped at the picture's white first, so a lamp's surroundings, "
             "burnt out in the picture, count no more than white). ★ a default, ◆ on the "
             "Pareto front (nothing both faster and more accurate in RMS).", ""]
    against_reference = "the reference; hierarchical's seconds are its whole solve's"
    for sweep, against in (("form factors", against_reference),
                           ("solvers", "direct on the default method's matrix")):
        lines += [f"## {sweep} (error against {against})", "",
                  "| | setting | seconds | RMS | max | RMS as pictured | note |",
                  "|---|---|---|---|---|---|---|"]
        for t in sorted((t for t in trials if t.sweep == sweep), key=lambda t: t.seconds):
            mark = ("★" if t.default else "") + ("◆" if t.front else "")
            lines.append(f"| {mark} | {t.label} | {t.seconds:.2f} | {t.rms:.2e} | "
                         f"{t.largest:.2e} | {t.pictured:.2e} | {t.note} |")
        lines.append("")
    return "\n".join(lines + [footnote, ""])


def _plot(trials, own_error, title, filename):
    plt = pyplot()
    figure, panels = plt.subplots(1, 2, figsize=(11, 4.4), dpi=100)
    for axes, sweep in zip(panels, ("form factors", "solvers")):
        group = [t for t in trials if t.sweep == sweep and np.isfinite(t.rms)]
        for name in dict.fromkeys(t.name for t in group):
            mine = [t for t in group if t.name == name]
            line, = axes.loglog([t.seconds for t in mine], [max(t.rms, 1e-17) for t in mine],
                                "o", label=name, alpha=0.8)
            for t in mine:
                if t.default:
                    axes.loglog(t.seconds, max(t.rms, 1e-17), "*", markersize=16,
                                color=line.get_color(), markeredgecolor="black")
                text = ",".join(str(v) for v in t.knobs.values())
                axes.annotate(text, (t.seconds, max(t.rms, 1e-17)), fontsize=6,
                              xytext=(3, 3), textcoords="offset points")
        front = sorted((t for t in group if t.front), key=lambda t: t.seconds)
        if front:
            axes.step([t.seconds for t in front], [max(t.rms, 1e-17) for t in front],
                      where="post", color="grey", linestyle="--", label="Pareto front")
        if sweep == "form factors":
            axes.axhline(own_error, color="grey", linestyle=":", label="reference's own error")
        axes.set_xlabel("seconds")
        axes.set_ylabel("RMS error (luminance / near-white)")
        axes.set_title(f"{sweep}: {title}" if sweep == "form factors"
                       else "solvers (against direct), default form factors", fontsize=9)
        axes.grid(True, which="both", alpha=0.3)
        axes.legend(fontsize=7, loc="lower left")
    figure.tight_layout()
    with replacing(filename) as part:
        figure.savefig(part)
    plt.close(figure)
