"""The README's table of Pareto fronts (``prosim compare --readme``): :func:`prosim.compare`
on each of :data:`FRONT_SCENES` at full settings, the form-factor settings on each front
side by side (:mod:`prosim.bench.readme` writes it between its markers)."""
from __future__ import annotations

import os
import tempfile
from pathlib import Path

from ..compare import compare
from .readme import caption, minutes, scientific, thousands

FRONT_SCENES = ("room", "cube_in_cube")      # the README's fronts, side by side


def readme_fronts() -> dict:
    """``compare`` on each of :data:`FRONT_SCENES` at full settings, into scratch folders
    (``prosim pictures room_pareto`` makes the README's plot): {scene: its result}."""
    with tempfile.TemporaryDirectory() as scratch:
        return {name: compare(name, Path(scratch) / name, quick=False)
                for name in FRONT_SCENES}


def fronts_table(results: dict, seconds: float) -> str:
    """The README's table of the form-factor fronts (:mod:`prosim.bench.readme`), a pair of
    columns per scene: each setting on its Pareto front (★ a default), its seconds, RMS and
    RMS as pictured; then the hemicube's errors and each reference's own."""
    columns = []
    for name, result in results.items():
        front = sorted((t for t in result["trials"] if t.sweep == "form factors" and t.front),
                       key=lambda t: t.seconds)
        columns.append([f"{'★ ' if t.default else ''}{t.label} | {t.seconds:.2f} | "
                        f"{t.rms:.1e} | {t.pictured:.1e}" for t in front])
    heading = " | ".join(f"`{name}`, {thousands(result['patches'])} patches | s | RMS | "
                         "as pictured" for name, result in results.items())
    lines = [caption(f"`prosim compare --readme`: {minutes(seconds)} here, {os.cpu_count()} "
                     "cores, one run a scene; the settings on each scene's Pareto front of "
                     "form factors, ★ a default:"), "",
             f"| {heading} |", "|" + "---|" * 4 * len(results)]
    for k in range(max(len(c) for c in columns)):
        lines.append("| " + " | ".join(c[k] if k < len(c) else " |  |  | " for c in columns)
                     + " |")
    said = []
    for name, result in results.items():
        hemicube = [t for t in result["trials"] if t.sweep == "form factors"
                    and t.name == "hemicube"]
        plain = [t.rms for t in hemicube if set(t.knobs) == {"resolution"}]
        ordered = [t.rms for t in hemicube if t.knobs.get("sample_order", 1) > 1]
        own = scientific(result["reference"]["own_rms_error"], 0)
        said.append(f"`{name}`: the hemicube's RMS error {100 * min(plain):.1f} to "
                    f"{100 * max(plain):.1f} % over its resolutions"
                    + (f", {100 * ordered[0]:.1f} % with sample_order=2" if ordered else "")
                    + f"; the reference's own {own}")
    for name, result in results.items():
        links = [t for t in result["trials"] if t.name == "hierarchical"]
        if links:
            said.append(f"`{name}`, hierarchical (patches not split) at eps "
                        + ", ".join(f"{t.knobs['eps']:g}: RMS {scientific(t.rms)} in "
                                    f"{t.seconds:.1f} s" for t in links)
                        + (", on the front" if any(t.front for t in links) else
                           ", none on the front"))
    return "\n".join(lines) + "\n\n" + caption("; ".join(said) + ".") + "\n"
