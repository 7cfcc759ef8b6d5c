"""Patches and solutions -> pictures (pyvista, off screen where there is no display)."""
from ..patches.smoothing import vertex_radiosity
from ..photometry import auto_exposure
from .animate import convergence, fly, orbit, orbit_cameras, path_cameras
from .interactive import inline, view_3d
from .links import draw_links, link_lines
from .plots import comparison, convergence_plot, error_plot
from .preview import preview
from .tonemap import tone_map
from .views import pixels, render, render_frames

__all__ = ["preview", "render", "render_frames", "pixels", "vertex_radiosity", "auto_exposure",
           "tone_map", "orbit", "orbit_cameras", "fly", "path_cameras", "convergence",
           "inline", "view_3d", "comparison", "convergence_plot", "error_plot", "draw_links",
           "link_lines"]
