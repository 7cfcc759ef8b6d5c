"""Patches and solutions -> pictures (pyvista, off screen where there is no display)."""
from .animate import convergence, fly, orbit, orbit_cameras, path_cameras
from .plots import comparison, convergence_plot, error_plot
from .preview import preview
from .tonemap import auto_exposure, tone_map
from .vertices import vertex_radiosity
from .views import pixels, render, render_frames

__all__ = ["preview", "render", "render_frames", "pixels", "vertex_radiosity", "auto_exposure",
           "tone_map", "orbit", "orbit_cameras", "fly", "path_cameras", "convergence",
           "comparison", "convergence_plot", "error_plot"]
