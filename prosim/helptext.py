"""What ``prosim --help`` and ``prosim run --help`` list, read from the registries.

The methods, solvers and their knobs come from ``METHODS`` and ``SOLVERS`` (each knob with
the default an instance gets, so quick mode's lower defaults show where they apply), the
hierarchical knobs from :func:`prosim.hierarchical.solve`'s signature, the default patch
size from :func:`prosim.patches.meshing.default_max_edge` and the files from
``prosim.run.OUTPUTS``: a method or knob added there shows here with nothing to copy.
"""
from __future__ import annotations

import dataclasses
import inspect
import sys
import textwrap

from .formfactors import DEFAULT_METHOD, METHODS
from .hierarchical import solve as solve_hierarchical
from .patches.meshing import default_max_edge
from .run import OUTPUTS
from .solvers import SOLVERS

WIDTH = 88


def _summary(cls) -> str:
    """The first line of the module docstring of ``cls``, less its leading name."""
    doc = (sys.modules[cls.__module__].__doc__ or "").strip().splitlines()
    line = doc[0] if doc else ""
    line = line.split(": ", 1)[1] if line.startswith("``") and ": " in line else line
    return line.rstrip(".")


def _knobs(cls) -> str:
    """'name=default, ...' for the dataclass ``cls``, the defaults of a fresh instance."""
    unit = cls()
    values = [f"{f.name}={getattr(unit, f.name)!r}" for f in dataclasses.fields(cls)]
    return "knobs: " + ", ".join(values) if values else "no knobs"


def _entry(name: str, text: str, knobs: str) -> list[str]:
    head = textwrap.wrap(f"{name:13s}{text}", WIDTH, initial_indent="  ",
                         subsequent_indent=" " * 15)
    return head + textwrap.wrap(knobs, WIDTH, initial_indent=" " * 15,
                                subsequent_indent=" " * 22)


def hierarchical_knobs() -> str:
    """'name=default, ...' of :func:`prosim.hierarchical.solve`'s keyword arguments."""
    parameters = inspect.signature(solve_hierarchical).parameters.values()
    return ", ".join(f"{p.name}={p.default!r}" for p in parameters
                     if p.default is not inspect.Parameter.empty and p.name != "progress")


def run_epilog() -> str:
    """The text after ``prosim run --help``'s options."""
    lines = textwrap.wrap(f"form-factor methods (--method NAME, default {DEFAULT_METHOD}; "
                          "knobs with -k NAME=VALUE, defaults shown):", WIDTH)
    for name, cls in METHODS.items():
        occlusion = "sees occluders" if cls.handles_occlusion else "ignores occluders"
        lines += _entry(name, f"{_summary(cls)}; {occlusion}", _knobs(cls))
    lines += ["", "solvers (--solver NAME; default auto, chosen by size and memory; their "
              "knobs from Python:", "prosim.solve(patches, F, NAME, **knobs)):"]
    for name, cls in SOLVERS.items():
        lines += _entry(name, _summary(cls), _knobs(cls))
    lines += [""] + textwrap.wrap(
        "hierarchical radiosity (--hierarchical [EPS], no form-factor method or solver; "
        f"knobs from Python, prosim.hierarchical.solve): {hierarchical_knobs()}", WIDTH)
    size = (default_max_edge.__doc__ or "").strip().splitlines()[0].rstrip(".")
    lines += [""] + textwrap.wrap(f"patch size (--patch-size): default {size[0].lower()}"
                                  f"{size[1:]}.", WIDTH)
    lines += [""] + textwrap.wrap("writes into --out (default prosim-out/SCENE): "
                                  + ", ".join(OUTPUTS) + ".", WIDTH)
    return "\n".join(lines)


def main_epilog() -> str:
    """The text after ``prosim --help``'s commands."""
    return "\n".join(textwrap.wrap(
        f"form-factor methods: {', '.join(METHODS)} (default {DEFAULT_METHOD}); solvers: "
        f"{', '.join(SOLVERS)} (default auto); or --hierarchical. "
        "prosim run --help gives their knobs and defaults.", WIDTH))
