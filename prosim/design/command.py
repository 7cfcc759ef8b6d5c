"""``prosim design SCENE``: luminaire brightness (and wall lightness) for a target, least light.

Parts are named on the command line (``--part desk=wood,up,z=0.7:0.8``: the patches of a
material, facing up or down, with centroids in a height range). The targets: a least mean
illuminance on a part (``--at-least desk=500``, lux) and a least uniformity, min / mean
(``--uniformity desk=0.7``). The variables: a scale on the emission of each emitting
material named by ``--vary``, and on the reflectance of each material named by
``--lighten``. The luminous flux is minimised, by each algorithm asked for; the report
compares them (evaluations, seconds) and the pictures show the room before and after, at
one exposure: the exposure rule's (:mod:`prosim.render.exposure`) for the brighter of them.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ProsimError
from ..files import FolderClaim, write_text
from ..formfactors import form_factors, get_method
from ..patches import make_patches
from ..records import Solution
from ..render import render
from ..render.exposure import view_exposure
from ..scene.loader import load_scene
from .differentiable import float64
from .lighting import (DesignError, LightingModel, Variable, mean_over, optimise, part,
                       uniformity)

FACING = {"up": (0, 0, 1), "down": (0, 0, -1)}
OUTPUTS = ("report.md", "before.png", "after.png")


def parse_part(text: str, patches):
    """'desk=wood,up,z=0.7:0.8' -> ('desk', patch indices)."""
    if "=" not in text:
        raise DesignError(f"part {text!r} must look like name=material[,up|down][,z=lo:hi]")
    name, spec = text.split("=", 1)
    material, *rest = spec.split(",")
    facing = within = None
    for token in rest:
        if token in FACING:
            facing = FACING[token]
        elif token.startswith("z=") and ":" in token:
            lo, hi = (float(v) for v in token[2:].split(":"))
            within = ((-np.inf, -np.inf, lo), (np.inf, np.inf, hi))
        else:
            raise DesignError(f"part {name!r}: {token!r} is neither up, down nor z=lo:hi")
    return name, part(patches, material, facing, within)


def _pairs(texts, what):
    out = {}
    for text in texts or []:
        if "=" not in text:
            raise DesignError(f"{what} {text!r} must look like part=value")
        name, value = text.split("=", 1)
        try:
            out[name] = float(value)
        except ValueError:
            out[name] = np.nan
        if not np.isfinite(out[name]) or out[name] < 0:
            raise DesignError(f"{what} {text!r}: {value!r} is not a number >= 0; give one such "
                              "as 100")
    return out


def design(scene_name, out=None, parts=(), at_least=(), uniform=(), vary=(), lighten=(),
           algorithms=("SLSQP", "COBYLA"), resolution: int = 32, force=False,
           progress=True) -> dict:
    """Optimise a scene's lighting (see the module's text) and write ``out``: report.md,
    before.png, after.png. Returns ``outcomes`` (algorithm -> Outcome), ``best``, ``figures``
    (before / after: flux, and per part its mean lux and min / mean) and ``folder``."""
    stem = Path(str(scene_name)).stem
    out = Path(out) if out is not None else Path("prosim-out") / f"design-{stem}"
    method = get_method("hemicube", resolution=resolution)        # checked before any work
    targets, uniformities = _pairs(at_least, "--at-least"), _pairs(uniform, "--uniformity")
    with FolderClaim(out):          # one design at a time writes here
        earlier = [name for name in OUTPUTS if (out / name).exists()]
        if earlier and not force:
            raise ProsimError(f"{out} already holds a design ({', '.join(earlier)}); give another "
                              "--out, or --force to overwrite it")
        say = print if progress else (lambda *a, **k: None)
        scene = load_scene(scene_name)
        patches = make_patches(scene)
        named = dict(parse_part(text, patches) for text in parts)
        for name in [*targets, *uniformities]:
            if name not in named:
                raise DesignError(f"no part named {name!r}: name it with --part "
                                  f"{name}=material,...")
        if not targets and not uniformities:
            raise DesignError("give a target: --at-least PART=LUX and/or --uniformity "
                              "PART=RATIO")
        variables = [Variable(m, "emission", part(patches, m), 0.0, 10.0) for m in vary]
        variables += [Variable(m, "reflectance", part(patches, m), 0.5,
                               round(0.95 / patches.reflectance[part(patches, m)].max(), 3))
                      for m in lighten]
        for v in variables:
            if v.kind == "emission" and patches.emission[v.patches].max() <= 0:
                raise DesignError(f"--vary {v.name}: that material emits nothing; vary an "
                                  "emitting one (or lighten it with --lighten)")
        say(f"design {scene.name}: {patches.n} patches; form factors hemicube {resolution}",
            flush=True)
        model = LightingModel(patches, form_factors(patches, method),
                              variables)
        areas = patches.areas

        def at_least_lux(where, lux):
            return lambda m, x: mean_over(m.illuminance(x), areas, where) / lux - 1

        def at_least_uniform(where, u):
            return lambda m, x: uniformity(m.illuminance(x), areas, where) / u - 1

        constraints = {f"{name} >= {lux:g} lux": at_least_lux(named[name], lux)
                       for name, lux in targets.items()}
        constraints.update({f"{name} uniformity >= {u:g}": at_least_uniform(named[name], u)
                            for name, u in uniformities.items()})
        scale = float(np.asarray(model.flux(model.start)))
        outcomes = {}
        for algorithm in algorithms:
            outcomes[algorithm] = optimise(model, lambda m, x: m.flux(x) / scale, constraints,
                                           algorithm, tol=1e-5)
            o = outcomes[algorithm]
            say(f"{algorithm}: {o.evaluations} evaluations, {o.seconds:.1f} s, flux "
                f"{o.objective:.4f} of the start's, variables {np.round(o.x, 4).tolist()}",
                flush=True)
        best = min(outcomes.values(), key=lambda o: o.objective)
        with float64():
            before, after = (np.asarray(model.radiosity(x)) for x in (model.start, best.x))
            figures = {label: _figures(model, x, named, areas) for label, x in
                       (("before", model.start), ("after", best.x))}
        # one exposure for both, the rule's for the brighter (prosim.render.exposure), so
        # that neither picture shows its walls white and the change is seen as it is
        exposure = min(view_exposure(patches, b) for b in (before, after))
        for label, b in (("before", before), ("after", after)):
            render(Solution(b, areas, "design", patches=patches),
                   filename=out / f"{label}.png", exposure=exposure)
        write_text(out / "report.md",
                   _report(scene.name, patches.n, model, outcomes, best, figures, constraints))
        say(f"wrote {out}/: {', '.join(OUTPUTS)}")
    return {"outcomes": outcomes, "best": best, "figures": figures, "folder": out}


def _figures(model, x, named, areas) -> dict:
    lux = np.asarray(model.illuminance(x))
    out = {"flux (lm)": float(np.asarray(model.flux(x)))}
    for name, where in named.items():
        mean = float(areas[where] @ lux[where] / areas[where].sum())
        out[f"{name} mean lux"] = mean
        out[f"{name} min / mean"] = float(lux[where].min() / mean)
    return out


def _report(scene, n, model, outcomes, best, figures, constraints) -> str:
    rows = "\n".join(f"| {o.algorithm} | {o.evaluations} | {o.seconds:.1f} | {o.objective:.4f} | "
                     f"{', '.join(f'{v:.4g}' for v in o.x)} | {o.status} |"
                     for o in outcomes.values())
    names = ", ".join(f"{v.name} ({v.kind})" for v in model.variables)
    measures = "\n".join(f"| {k} | {figures['before'][k]:.4g} | {figures['after'][k]:.4g} |"
                         for k in figures["before"])
    return f"""# {scene}: lighting design

{n} patches. Least luminous flux subject to: {', '.join(constraints)}.
Variables (scales on the scene's values): {names}.

| algorithm | evaluations | seconds | flux / start's | variables | status |
|---|---|---|---|---|---|
{rows}

| measure | before | after ({best.algorithm}) |
|---|---|---|
{measures}

(Uniformity is constrained through a smooth minimum that never exceeds the true one.)

| before | after (same exposure) |
|---|---|
| ![](before.png) | ![](after.png) |
"""
