"""Sliders for the lessons: a student moves ρ, a resolution, the shots or eps and sees the
result drawn again (ipywidgets), and the same cell runs headless as well.

``play(draw, rho=FloatSlider(...))`` calls ``draw(rho=...)`` at the sliders' values at once
and shows what it returns as the cell's own output (a matplotlib Figure, or text): so
``prosim lessons run``, CI and the course site, which have no widget front end, show the
first drawing. In Jupyter the sliders sit above it; moving one draws again in its place
(an IPython display that is updated, not a second output).
"""
from __future__ import annotations

from typing import Callable

from .errors import ProsimError


class Text(str):
    """Text shown as it is (a plain ``str`` would show with its quotes)."""

    def _repr_pretty_(self, printer, cycle):
        printer.text(str(self))


def play(draw: Callable, **sliders):
    """Show ``draw(**values)`` now and draw again whenever a slider moves.

    Parameters
    ----------
    draw : callable
        Called with one keyword per slider, at its value; returns what to show: a
        matplotlib Figure (closed after it is shown, so it is not shown twice), a str, or
        anything IPython can display.
    **sliders : ipywidgets value widgets (FloatSlider, IntSlider, SelectionSlider, ...)

    Returns
    -------
    The first drawing's value (a check cell can look at it). Assign it
    (``shown = play(...)``): a cell that ends in ``play(...)`` would show it a second time.
    """
    import ipywidgets
    from IPython.display import display

    for name, slider in sliders.items():
        if not isinstance(slider, ipywidgets.ValueWidget):
            raise ProsimError(f"play: {name}={slider!r} is not a slider; give a widget, e.g. "
                              f"{name}=ipywidgets.FloatSlider(value={slider!r}, min=..., "
                              "max=...)")

    def shown(**values):
        result = draw(**values)
        if hasattr(result, "savefig"):
            import matplotlib.pyplot as plt
            plt.close(result)
        return Text(result) if isinstance(result, str) else result

    display(ipywidgets.HBox(list(sliders.values())))
    first = shown(**{name: s.value for name, s in sliders.items()})
    handle = display(first, display_id=True)

    def again(_change):
        drawing = shown(**{name: s.value for name, s in sliders.items()})
        if handle is None:              # no IPython shell (a plain script): show it below
            display(drawing)
        else:
            handle.update(drawing)

    for slider in sliders.values():
        slider.observe(again, names="value")
    return first
