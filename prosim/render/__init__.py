"""Patches -> pictures (pyvista, off screen where there is no display)."""
from .preview import preview

__all__ = ["preview"]
