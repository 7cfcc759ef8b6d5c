"""``prosim run``: the whole job on one scene, written to a folder with a short report.

load -> mesh -> form factors -> solve -> render, each stage timed and its memory peak taken,
with a progress display for the long ones. With ``adaptive`` (a threshold), form factors and
solve make one stage, :func:`prosim.adaptive.refine`: the patches shoot, elements split where
the light changes, and the pictures show the elements. With ``hierarchical`` (an eps), they
are :func:`prosim.hierarchical.solve`: links between nodes and clusters instead of a
matrix, and the pictures show its leaves. The folder gets:

- ``solution.npz``: the radiosities with their patches (``Solution.load`` reads it back, and
  any number of new views can be drawn from it without solving again);
- ``gouraud.png`` (the scene's camera) and ``flat_wireframe.png`` (the patches the solver saw);
- ``convergence.png``: residual and unshot power against time;
- ``report.md``: the pictures, the patch count, what was run, time and memory per stage,
  and the files of this run with their checksums.

One run at a time writes into a folder (a second is refused, naming the first's pid). The
files are written under temporary names and replace an earlier run's only when all of them
are there, the report last; a run that fails or is interrupted (Ctrl-C, SIGTERM) leaves
the earlier files as they were, and a folder it created and left empty is removed.
"""
from __future__ import annotations

import os
from pathlib import Path

from . import interrupts
from .adaptive import CRITERIA, refine
from .bounds import Knob, check_knobs
from .errors import MeshError, ProsimError, SolverError
from .export import FORMATS as EXPORT_FORMATS
from .export import export as export_solution
from .files import FolderClaim, checksum_table, temporary_name, write_text
from .formfactors import form_factors, get_method
from .hierarchical import KNOBS as HIERARCHICAL_KNOBS
from .hierarchical import solve as solve_hierarchical
from .memory import measured
from .patches import make_patches
from .render import render
from .render.plots import convergence_plot
from .scene.loader import load_scene
from .solvers import get_solver, solve
from .solvers.base import RUN_KNOBS
from .trade import choose

OUTPUTS = ("solution.npz", "gouraud.png", "flat_wireframe.png", "convergence.png", "report.md")


def run(scene_name, out=None, method: str = "hemicube", solver: str = "auto",
        patch_size: float | None = None, params=None, knobs=None, force: bool = False,
        progress: bool = True, size=(800, 600), adaptive: float | bool | None = None,
        budget: float | None = None, accuracy: float | None = None,
        criterion: str = "max", max_steps: int = 10_000,
        hierarchical: float | bool | None = None, export=()) -> dict:
    """Run the pipeline on a scene and write the pictures and report into ``out``.

    Parameters
    ----------
    scene_name : str or Path
        A scene name (``prosim scenes``) or a .py / .toml file.
    out : str or Path, optional
        The folder to write; default ``prosim-out/<scene>``. A folder holding an earlier run's
        files is an error unless ``force``.
    method, solver : str
        Form-factor method and solver names (``solver="auto"`` picks by size and memory).
    patch_size : float, optional
        Target patch edge length (default: the scene's, see ``make_patches``).
    params, knobs : mapping, optional
        Scene parameters; form-factor method parameters.
    adaptive : float or True, optional
        Refine adaptively to this threshold, or to the criterion's default with True (see
        :func:`prosim.adaptive.refine`).
    criterion : {"max", "rms"}
        What ``adaptive`` keeps down: the worst change between neighbours, or each
        element's share of the RMS error.
    hierarchical : float or True, optional
        Hierarchical radiosity with clustering to this eps, or to its default with True
        (see :func:`prosim.hierarchical.solve`): no form factors, no ``solver``.
    max_steps : int
        Steps the solver may take (a solver that would need more says so before it starts;
        progressive, whose estimate is an upper bound, prints it and runs).
    budget, accuracy : float, optional
        Instead of ``method`` and ``knobs``: the form-factor setting predicted most accurate
        within ``budget`` seconds, or fastest to an RMS error of ``accuracy``, from the
        measured trade (:func:`prosim.trade.choose`); the report says what it chose and why.
    export : sequence of str, optional
        Formats to write the solution in as well, as ``solution.FORMAT`` (``"ply"``,
        ``"glb"``, ``"vtp"``, ``"obj"``; see :mod:`prosim.export`).

    Returns
    -------
    dict
        ``folder``, ``files`` (name -> Path), ``stages`` (name -> (seconds, peak bytes)),
        ``solution``.
    """
    _check_names(method, knobs, solver, criterion, budget, accuracy, max_steps,   # before
                 patch_size, adaptive, hierarchical)                             # any work
    exports = _export_names(export)
    names = OUTPUTS[:-1] + exports + OUTPUTS[-1:]                      # the report last
    out = Path(out) if out is not None else Path("prosim-out") / Path(str(scene_name)).stem
    with FolderClaim(out):
        earlier = [name for name in names if (out / name).exists()]
        if earlier and not force:
            raise ProsimError(f"{out} already holds a run ({', '.join(earlier)}); give "
                              "another --out, or --force to overwrite it")
        # every output is written under a temporary name; only when all are there do they
        # replace the earlier run's, the report last: an interrupted run leaves those whole
        parts = {name: temporary_name(out / name) for name in names}
        try:
            stages: dict[str, tuple[float, int | None]] = {}

            def stage(name, work):
                if progress:
                    print(f"{name} ...", flush=True)
                result, seconds, rise = measured(work)
                stages[name] = (seconds, rise)
                interrupts.check()          # a Ctrl-C that a library swallowed stops here
                return result

            scene, patches, F, solution, refined, choice, links = _pipeline(
                stage, scene_name, params, patch_size, method, knobs, solver, adaptive,
                criterion, budget, accuracy, max_steps, progress, hierarchical)

            def pictures():
                solution.save(parts["solution.npz"])
                render(solution, filename=parts["gouraud.png"], size=size)
                render(solution, filename=parts["flat_wireframe.png"], shading="flat",
                       wireframe=True, size=size)
                convergence_plot(solution, parts["convergence.png"], "residual")
                for name in exports:
                    export_solution(solution, parts[name])

            stage("render", pictures)
            written = {name: parts[name] for name in names if name != "report.md"}
            write_text(parts["report.md"], _report(scene, patches, F, solution, stages,
                                                   refined, choice, checksum_table(written),
                                                   links))
            for name in names:
                os.replace(parts[name], out / name)
        finally:
            for part in parts.values():
                part.unlink(missing_ok=True)
    if progress:
        print(f"wrote {out}/: {', '.join(names)}")
    return {"folder": out, "files": {name: out / name for name in names}, "stages": stages,
            "solution": solution}


def _export_names(export) -> tuple[str, ...]:
    """("solution.glb", ...) for ``export`` ("glb", ...), or a ProsimError naming a format
    that is not one (before any work)."""
    if isinstance(export, str):
        export = [part for part in export.split(",") if part.strip()]
    names = []
    for fmt in export:
        fmt = fmt.strip().lower().lstrip(".")
        if f".{fmt}" not in EXPORT_FORMATS:
            known = ", ".join(f[1:] for f in EXPORT_FORMATS)
            raise ProsimError(f"cannot export to {fmt!r}; give some of {known}, e.g. "
                              "--export glb,vtp")
        if f"solution.{fmt}" not in names:
            names.append(f"solution.{fmt}")
    return tuple(names)


# the numbers a run takes beside the method's and solver's knobs
RUN_NUMBERS = {"patch_size": Knob(1e-6, 1e6, why="a patch edge in scene units"),
               "budget": Knob(1e-9, 1e7, why="seconds"),
               "accuracy": Knob(1e-9, 1, why="an RMS radiosity error, relative"),
               "adaptive": Knob(1e-9, 1, why="a change in light, as a fraction of white")}


def _check_names(method, knobs, solver, criterion, budget, accuracy, max_steps, patch_size,
                 adaptive, hierarchical=None) -> None:
    """The names and knobs a run was given, checked (each an error listing the valid ones)
    before a scene is loaded or a folder made."""
    if hierarchical is not None:
        given = [name for name, value in (("adaptive", adaptive), ("budget", budget),
                                          ("accuracy", accuracy)) if value is not None]
        if given or solver != "auto" or knobs:
            given += ["solver"] * (solver != "auto") + ["knobs"] * bool(knobs)
            raise ProsimError(f"hierarchical radiosity makes its own links: give it without "
                              f"{', '.join(given)}")
        if hierarchical is not True:
            check_knobs("run", {"eps": hierarchical}, {"eps": HIERARCHICAL_KNOBS["eps"]},
                        ProsimError)
    elif budget is None and accuracy is None:
        get_method(method, **dict(knobs or {}))
    if solver != "auto":
        get_solver(solver)
    if criterion not in CRITERIA:
        raise MeshError(f"criterion is {criterion!r}; give one of {CRITERIA}")
    check_knobs("run", {"max_steps": max_steps}, RUN_KNOBS, SolverError)
    numbers = {"patch_size": patch_size, "budget": budget, "accuracy": accuracy,
               "adaptive": None if adaptive is True else adaptive}
    check_knobs("run", {k: v for k, v in numbers.items() if v is not None}, RUN_NUMBERS,
                ProsimError)


def _pipeline(stage, scene_name, params, patch_size, method, knobs, solver, adaptive,
              criterion, budget, accuracy, max_steps, progress, hierarchical=None):
    """load -> mesh -> (choose) -> form factors -> solve, or refine, or hierarchical: each
    a ``stage``."""
    scene = stage("load", lambda: load_scene(scene_name, **dict(params or {})))
    patches = stage("mesh", lambda: make_patches(scene, max_edge=patch_size))
    if hierarchical is not None:
        eps = {} if hierarchical is True else {"eps": hierarchical}
        result = stage("hierarchical", lambda: solve_hierarchical(
            patches, max_steps=max_steps, progress=progress, **eps))
        return scene, patches, None, result.solution, None, None, result
    choice = None
    if budget is not None or accuracy is not None:
        choice = choose(patches.n, budget=budget, accuracy=accuracy)
        method, knobs = choice.method, choice.knobs
        if progress:
            print(f"chose {choice.reason}", flush=True)
    refined = None
    if adaptive is None:
        F = stage("form factors", lambda: form_factors(patches, method, progress=progress,
                                                       **dict(knobs or {})))
        solution = stage("solve", lambda: solve(patches, F, solver, max_steps=max_steps,
                                                progress=progress))
    else:
        refined = stage("refine", lambda: refine(
            patches, get_method(method, **dict(knobs or {})),
            threshold=None if adaptive is True else adaptive, solver=solver,
            progress=progress, criterion=criterion))
        F, solution = refined.result.patch_factors, refined.result.element_solution
    return scene, patches, F, solution, refined, choice, None


def _report(scene, patches, F, solution, stages, refined=None, choice=None,
            files="", links=None) -> str:
    mib = lambda b: "-" if b is None else f"{b / 2 ** 20:.0f}"
    rows = "\n".join(f"| {name} | {seconds:.2f} | {mib(memory)} |"
                     for name, (seconds, memory) in stages.items())
    chosen = solution.parameters.get("auto")
    chosen_by = "" if choice is None else f" (chose {choice.reason})"
    power = solution.power()
    mesh = f"{patches.n} patches"
    if refined is not None:
        counts = ", ".join(f"{m} ({k} split)" for m, k in refined.rounds)
        mesh = (f"{patches.n} patches shoot, {solution.patches.n} elements receive "
                f"(adaptive, criterion {refined.criterion}, threshold {refined.threshold:g}; "
                f"elements per round: {counts})")
    if links is None:
        factors = (f"form factors `{F.method}` {dict(F.parameters)}{chosen_by}; row sums\n"
                   f"  {F.row_sums().min():.4f} .. {F.row_sums().max():.4f}")
    else:
        f = links.figures
        mesh = (f"{patches.n} patches, {f['leaves']} leaves (hierarchical radiosity, eps "
                f"{solution.parameters['eps']:g}; {f['clusters']} clusters)")
        factors = (f"{f['links']} links ({f['cluster_links']} with clusters), "
                   f"{f['rays']} shadow rays, {f['passes']} passes, refinement "
                   f"{f['stopped']}")
    return f"""# {scene.name}: radiosity

![Gouraud shading, the scene's camera](gouraud.png)

![The patches, flat: one radiosity each](flat_wireframe.png)

- {mesh}; {factors}
- solver `{solution.solver}`{f' (auto: {chosen})' if chosen else ''}: {solution.steps} steps,
  residual {solution.history['residual'][-1]:.1e}, {'converged' if solution.converged else 'NOT converged'}
- power leaving all surfaces (r, g, b): {', '.join(f'{p:.4g}' for p in power)}
- pictures: exposure chosen automatically (lit surfaces near white, lamps burnt out); draw more
  views from `solution.npz` with `prosim.render(prosim.Solution.load(...), camera)`.

| stage | seconds | memory peak above start, MiB |
|---|---|---|
{rows}

![Convergence](convergence.png)

## Files of this run

`Solution.load` refuses a `solution.npz` that does not match its line here (a run that was
interrupted while it replaced the files).

{files}
"""
