"""What a knob may be: the bounds every form-factor method and solver declares for each of
its parameters, checked when it is made.

A bad knob is then an error naming the unit, the knob, the value and the range, before any
work: not ``resolution=10**9`` allocating terabytes, a NaN that loops, or a string that
fails deep inside numpy. The upper ends are where more stops buying accuracy (or where one
batch of the work would not fit in memory); each says why in ``why``.
"""
from __future__ import annotations

import math
import numbers
from dataclasses import dataclass


@dataclass(frozen=True)
class Knob:
    """The values one knob may take.

    Attributes
    ----------
    lo, hi : float, optional
        The closed range of a number (None for a flag or a choice).
    integer : bool
        Whole numbers only (a bool is not one).
    even : bool
        Even whole numbers only.
    choices : tuple of str
        The names a choice may be (empty: not a choice).
    flag : bool
        True or False only.
    why : str
        Why the range ends where it does, told with the error.
    """

    lo: float | None = None
    hi: float | None = None
    integer: bool = False
    even: bool = False
    choices: tuple = ()
    flag: bool = False
    why: str = ""

    def wanted(self) -> str:
        """What to give, in words: 'an even integer from 2 to 2048'."""
        if self.flag:
            return "True or False"
        if self.choices:
            return "one of " + ", ".join(map(repr, self.choices))
        whole = self.integer or self.even
        kind = "an even integer" if self.even else "an integer" if whole else "a number"
        lo, hi = (int(self.lo), int(self.hi)) if whole else (f"{self.lo:g}", f"{self.hi:g}")
        return f"{kind} from {lo} to {hi}"

    def accepts(self, value) -> bool:
        if self.flag:
            return isinstance(value, bool) or type(value).__name__ == "bool_"   # numpy's too
        if self.choices:
            return isinstance(value, str) and value in self.choices
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            return False
        if self.integer or self.even:
            if not isinstance(value, numbers.Integral):
                return False
            if self.even and value % 2:
                return False
        return math.isfinite(value) and self.lo <= value <= self.hi


def check_knobs(owner: str, values: dict, knobs: dict, error: type) -> None:
    """Raise ``error`` naming ``owner``, the knob, its value and what to give, for the first
    value in ``values`` (knob -> value) that its :class:`Knob` in ``knobs`` refuses; a knob
    with no declared bound is an error too (every knob must declare one)."""
    for name, value in values.items():
        knob = knobs.get(name)
        if knob is None:
            raise error(f"{owner}: knob {name!r} declares no bounds (a knob of a new unit "
                        "needs a Knob in its class's ``knobs``)")
        if not knob.accepts(value):
            why = f" ({knob.why})" if knob.why else ""
            raise error(f"{owner}: {name} is {value!r}; give {knob.wanted()}{why}")


SEED = Knob(0, 2 ** 32 - 1, integer=True)
FLAG = Knob(flag=True)
