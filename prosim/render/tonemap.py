"""Radiosity -> display colours: an exposure, clipping, and the sRGB transfer curve.

Radiosity (power per unit area leaving a surface) is proportional to the radiance a diffuse
surface shows, so the picture is the radiosity times an exposure, clipped at 1 (lamps burn
out white, as on film) and encoded with the sRGB curve (IEC 61966-2-1) for the screen.
"""
from __future__ import annotations

import numpy as np

from ..records import Patches

KEY = 0.9          # auto exposure maps the bright end of the lit surfaces (see below) here
PERCENTILE = 95    # ... taken as this percentile of their area-weighted luminance
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])   # Rec. 709 weights of linear R, G, B


def auto_exposure(patches: Patches, radiosity: np.ndarray) -> float:
    """The exposure that maps the PERCENTILE-th percentile (by area) of the luminance of the
    patches that do not emit to KEY: lit walls near white, lamps burnt out.

    Parameters
    ----------
    patches : Patches
    radiosity : (n, 3) float
    """
    lit = patches.emission.max(axis=1) <= 0
    if not lit.any():
        lit = np.ones(patches.n, bool)
    bright = weighted_percentile(np.asarray(radiosity)[lit] @ LUMINANCE, patches.areas[lit],
                                 PERCENTILE)
    if not bright > 0:
        return 1.0
    return KEY / bright


def weighted_percentile(values: np.ndarray, weights: np.ndarray, q: float) -> float:
    """The value below which ``q`` percent of the weight lies (values, weights: (n,))."""
    order = np.argsort(values)
    cumulative = np.cumsum(weights[order])
    k = min(int(np.searchsorted(cumulative, q / 100 * cumulative[-1])), len(order) - 1)
    return float(values[order][k])


def srgb(linear: np.ndarray) -> np.ndarray:
    """The sRGB encoding of linear values in [0, 1] (same shape)."""
    linear = np.clip(linear, 0.0, 1.0)
    return np.where(linear <= 0.0031308, 12.92 * linear, 1.055 * linear ** (1 / 2.4) - 0.055)


def tone_map(radiosity: np.ndarray, exposure: float) -> np.ndarray:
    """(..., 3) radiosity -> (..., 3) uint8 display colour."""
    if not (np.isfinite(exposure) and exposure > 0):
        raise ValueError(f"exposure is {exposure}; give a positive number (or None: automatic)")
    return np.round(255 * srgb(np.asarray(radiosity) * exposure)).astype(np.uint8)
