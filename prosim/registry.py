"""Name -> class registries of interchangeable units (form-factor methods, solvers).

Unknown names and knobs are errors listing the valid ones (pbrt's ReportUnused).
"""
from __future__ import annotations

import dataclasses


def instantiate(registry: dict, name: str, knobs: dict, what: str, error: type,
                also: str = ""):
    """``registry[name](**knobs)``, or ``error`` naming the valid names / knobs.

    ``what`` is the unit's kind in messages ("form-factor method", "solver"); ``also`` is
    appended to the list of valid names (e.g. " or 'auto'").
    """
    if name not in registry:
        raise error(f"unknown {what} {name!r}; valid {what.split()[-1]}s: "
                    f"{', '.join(sorted(registry))}{also}")
    cls = registry[name]
    valid = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(knobs) - set(valid))
    if unknown:
        raise error(f"{what.split()[-1]} {name!r} has no knob {', '.join(map(repr, unknown))}; "
                    f"its knobs: {', '.join(valid) or '(none)'}")
    return cls(**knobs)
