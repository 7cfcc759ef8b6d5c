"""Plots of solutions (matplotlib): convergence against time, and comparison panels.

- :func:`convergence_plot`: residual (or unshot power) against seconds for one solution or
  several side by side (solvers on one scene: who gets there first); :func:`error_plot`:
  their error against a reference solution, state by state, against seconds.
- :func:`comparison`: the same view under several solutions -- methods or solvers -- with,
  under each, the map of its error against a reference solution.
"""
from __future__ import annotations

from typing import Mapping

import numpy as np

from ..errors import RenderError
from ..records import Camera, Solution
from ..files import replacing
from ..photometry import auto_exposure, luminance_errors, weighted_percentile
from .views import render


def pyplot():
    """matplotlib.pyplot, drawing off screen (the Agg backend: no display needed)."""
    import matplotlib
    matplotlib.use("Agg")          # off screen: no display needed
    import matplotlib.pyplot as plt
    return plt


def _named(solutions) -> dict:
    if isinstance(solutions, Solution):
        return {solutions.solver: solutions}
    return dict(solutions)


def convergence_plot(solutions, filename, key: str = "residual") -> None:
    """Residual (``key="residual"``) or unshot power relative to the first (``"unshot"``)
    against seconds, log scale; ``solutions`` is a Solution or a mapping name -> Solution."""
    if key not in ("residual", "unshot"):
        raise RenderError(f"key is {key!r}; 'residual' or 'unshot'")
    plt = pyplot()
    figure, axes = plt.subplots(figsize=(6, 3.6), dpi=100)
    for name, solution in _named(solutions).items():
        values = np.asarray(solution.history[key], float)
        if key == "unshot" and values[0] > 0:
            values = values / values[0]
        axes.semilogy(solution.history["seconds"], np.maximum(values, 1e-17), marker="o",
                      markersize=3, label=f"{name}: {solution.steps} steps"
                      f"{'' if solution.converged else ' (NOT converged)'}")
    axes.set_xlabel("seconds")
    axes.set_ylabel("relative residual" if key == "residual" else "unshot power / first")
    axes.grid(True, which="both", alpha=0.3)
    axes.legend()
    figure.tight_layout()
    with replacing(filename) as part:
        figure.savefig(part)
    plt.close(figure)


def error_plot(solutions, reference: Solution, filename) -> dict:
    """Error against time: for each solution (a Solution or a mapping name -> Solution, solved
    with ``keep_states=True``), the area-weighted RMS of |L - L_ref| / L_white over its
    recorded states against the seconds they were reached (L: luminance; L_white as in
    :func:`comparison`). Returns name -> (seconds (s,), errors (s,))."""
    weights = reference.patches.areas / reference.patches.areas.sum()
    curves = {}
    plt = pyplot()
    figure, axes = plt.subplots(figsize=(6, 3.6), dpi=100)
    for name, solution in _named(solutions).items():
        if not solution.states:
            raise RenderError(f"{name!r} kept no states; solve with keep_states=True")
        errors = np.array([np.sqrt(weights @ luminance_errors(state, reference) ** 2)
                           for state in solution.states])
        seconds = np.asarray(solution.history["seconds"])[:len(errors)]
        curves[name] = (seconds, errors)
        axes.semilogy(seconds, np.maximum(errors, 1e-17), marker="o", markersize=3, label=name)
    axes.set_xlabel("seconds")
    axes.set_ylabel("RMS error against the reference\n(luminance / near-white)")
    axes.grid(True, which="both", alpha=0.3)
    axes.legend()
    figure.tight_layout()
    with replacing(filename) as part:
        figure.savefig(part)
    plt.close(figure)
    return curves


def comparison(solutions: Mapping[str, Solution], reference: Solution, filename,
               camera: Camera | None = None, size=(320, 240)) -> dict:
    """A panel: each solution's picture above the map of its error against ``reference``.

    All on the same patches, drawn at the reference's exposure. The error of a patch is
    |L - L_ref| / L_white, L the luminance of the radiosity and L_white the luminance that the
    reference's exposure shows near white (the bright end of the lit surfaces, not a lamp);
    one colour scale for all maps, ending at the largest 98th percentile (by area) of them.

    Returns
    -------
    dict
        name -> (largest, area-weighted RMS) error.
    """
    solutions = _named(solutions)
    patches = reference.patches
    for name, solution in solutions.items():
        if solution.radiosity.shape != reference.radiosity.shape:
            raise RenderError(f"{name!r} has {len(solution.radiosity)} patches, the reference "
                              f"{len(reference.radiosity)}: compare solutions of the same patches")
    exposure = auto_exposure(patches, reference.radiosity)
    errors = {name: luminance_errors(s.radiosity, reference) for name, s in solutions.items()}
    # the colour scale ends at the worst 98th percentile by area (a few patches at a lamp
    # would leave the rest black); the largest error is in each map's title
    top = max(weighted_percentile(e, patches.areas, 98) for e in errors.values()) or 1e-12
    plt = pyplot()
    figure, grid = plt.subplots(2, len(solutions), squeeze=False, dpi=100,
                                figsize=(size[0] / 100 * len(solutions), 2 * size[1] / 100 + 0.6))
    summary = {}
    for column, (name, solution) in enumerate(solutions.items()):
        error = errors[name]
        rms = float(np.sqrt((patches.areas * error ** 2).sum() / patches.areas.sum()))
        summary[name] = (float(error.max()), rms)
        picture = render(solution, camera, exposure=exposure, size=size)
        errormap = render(solution, camera, quantity=error, clim=(0.0, top), size=size,
                          label="error")
        grid[0, column].imshow(picture)
        grid[0, column].set_title(name, fontsize=9)
        grid[1, column].imshow(errormap)
        grid[1, column].set_title(f"max {error.max():.2e}, rms {rms:.2e}", fontsize=8)
        for axes in grid[:, column]:
            axes.axis("off")
    figure.tight_layout()
    with replacing(filename) as part:
        figure.savefig(part)
    plt.close(figure)
    return summary
