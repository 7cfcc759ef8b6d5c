"""Radiosity -> display colours: an exposure, clipping, and the sRGB transfer curve.

Radiosity (power per unit area leaving a surface) is proportional to the radiance a diffuse
surface shows, so the picture is the radiosity times an exposure (by default
:func:`prosim.render.exposure.view_exposure`: the area rule of
:func:`prosim.photometry.auto_exposure`, lowered for what the camera sees), clipped at 1
(lamps burn out white, as on film)
and encoded with the sRGB curve (IEC 61966-2-1) for the screen.
"""
from __future__ import annotations

import numpy as np

from ..errors import RenderError


def srgb(linear: np.ndarray) -> np.ndarray:
    """The sRGB encoding of linear values in [0, 1] (same shape)."""
    linear = np.clip(linear, 0.0, 1.0)
    return np.where(linear <= 0.0031308, 12.92 * linear, 1.055 * linear ** (1 / 2.4) - 0.055)


def tone_map(radiosity: np.ndarray, exposure: float) -> np.ndarray:
    """(..., 3) radiosity -> (..., 3) uint8 display colour."""
    if not (np.isfinite(exposure) and exposure > 0):
        raise RenderError(f"exposure is {exposure}; give a positive number (or None: automatic)")
    return np.round(255 * srgb(np.asarray(radiosity) * exposure)).astype(np.uint8)
