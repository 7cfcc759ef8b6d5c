"""Patches and solutions -> pictures (pyvista, off screen where there is no display)."""
from .preview import preview
from .tonemap import auto_exposure, tone_map
from .vertices import vertex_radiosity
from .views import pixels, render

__all__ = ["preview", "render", "pixels", "vertex_radiosity", "auto_exposure", "tone_map"]
