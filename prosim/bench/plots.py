"""The pictures of ``prosim bench`` (all): one per bench, from the figures in bench.json."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..files import replacing
from ..render.plots import pyplot


def plot_all(record: dict, out: Path) -> list[Path]:
    """Draw what the record holds into ``out``; returns the files written."""
    plt = pyplot()
    written = []
    for name, draw in (("formfactors", _formfactors), ("solvers", _solvers),
                       ("adaptive", _adaptive), ("scaling", _scaling), ("peers", _peers)):
        figures = record["benches"].get(name, {}).get("figures")
        if not figures:
            continue
        figure, axes = plt.subplots(figsize=(6.4, 4.2), dpi=100)
        draw(axes, figures)
        axes.grid(True, which="both", alpha=0.3)
        axes.legend(fontsize=7)
        figure.tight_layout()
        path = out / f"{name}.png"
        with replacing(path) as part:
            figure.savefig(part)
        plt.close(figure)
        written.append(path)
    return written


def _formfactors(axes, records):
    largest = max(r["n"] for r in records if r["case"] == "c")
    for r in (r for r in records if r["case"] == "c" and r["n"] == largest):
        label = f"{r['method']} {r['knobs'] or ''}".strip()
        axes.loglog(r["seconds"], max(r["entry error"] or 1e-17, 1e-17), "o", label=label)
    axes.set(xlabel="seconds", ylabel="largest entry error",
             title=f"form factors: inside the unit cube, n = {largest} a face")


def _solvers(axes, figures):
    stored = figures["stored"]
    cases = list(dict.fromkeys((r["scene"], r["patches"]) for r in stored))
    names = list(dict.fromkeys(r["solver"] for r in stored))
    width = 0.8 / len(cases)
    for k, (scene, n) in enumerate(cases):
        seconds = [next(r["seconds"] for r in stored if r["scene"] == scene and r["patches"] == n
                        and r["solver"] == name) for name in names]
        axes.bar(np.arange(len(names)) + k * width, seconds, width, label=f"{scene}, {n} patches")
    axes.set_xticks(np.arange(len(names)) + 0.4 - width / 2, names, fontsize=8)
    axes.set_yscale("log")
    axes.set(ylabel="seconds to residual 1e-6", title="solvers")


def _adaptive(axes, records):
    for scene in dict.fromkeys(r["scene"] for r in records):
        for kind, marker in (("uniform", "s-"), ("adaptive", "o-")):
            # an adaptive run is named by its series and threshold: "rms t=0.0014"
            mine = [r for r in records if r["scene"] == scene and (
                r["mesh"].startswith("uniform") if kind == "uniform" else " t=" in r["mesh"])]
            axes.loglog([r["elements"] for r in mine], [r["flat rms"] for r in mine], marker,
                        label=f"{scene} {kind}")
    axes.set(xlabel="elements", ylabel="flat RMS error (of the mean)",
             title="adaptive against uniform subdivision")


def _scaling(axes, figures):
    rows = figures["stored"]
    for column in ("hemicube", "analytic", "jacobi", "direct"):
        mine = [r for r in rows if f"{column} s" in r]
        p = figures["exponents"].get(f"{column} time")
        axes.loglog([r["patches"] for r in mine], [r[f"{column} s"] for r in mine], "o-",
                    label=f"{column} (~n^{p:.2f})" if p is not None else column)
    free = figures["matrix free"]
    axes.loglog([r["patches"] for r in free], [r["progressive s"] for r in free], "^--",
                label=f"progressive, no matrix ({free[0]['shots']} shots)" if free else None)
    axes.set(xlabel="patches", ylabel="seconds", title="time against patch count")


def _peers(axes, records):
    for tool in dict.fromkeys(r["tool"] for r in records):
        for case, marker in (("c", "o"), ("d", "s")):
            mine = [r for r in records if r["tool"] == tool and r["case"] == case]
            if mine:
                axes.loglog([r["seconds"] for r in mine],
                            [max(r["entry error"], 1e-17) for r in mine], marker + "-",
                            label=f"{tool} ({case})")
    axes.set(xlabel="seconds", ylabel="largest entry error",
             title="pyviewfactor beside PROSIM: (c) the cube, (d) cube around a cube")
