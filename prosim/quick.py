"""The one quality knob: ``PROSIM_QUICK=1`` lowers resolutions and sample counts (in the
methods' defaults, the default patch size, the benches' cases), never switches code paths.
"""
from __future__ import annotations

import os


def quick() -> bool:
    """True under PROSIM_QUICK=1: defaults drop to low resolutions and sample counts."""
    return os.environ.get("PROSIM_QUICK") == "1"
