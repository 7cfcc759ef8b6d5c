"""Photometry: the luminance of radiosities, the exposure a picture shows them at, and
errors measured as a picture shows them.

Shared below every stage that looks at light as an eye would: rendering (tone mapping),
adaptive subdivision (where the light changes, against the luminance shown near white),
comparisons and the design objectives.

Radiosity (power per unit area leaving a surface) is proportional to the radiance a diffuse
surface shows, so its luminance is the Rec. 709 weighting of its three bands, and an
exposure maps it to the screen: :func:`auto_exposure` puts the bright end of the lit
surfaces at ``KEY`` (lamps burn out white, as on film).
"""
from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:            # annotations only: photometry sits below the records
    from .records import Patches, Solution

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


def luminance_errors(radiosity: np.ndarray, reference: Solution,
                     pictured: bool = False) -> np.ndarray:
    """(n,) |L - L_ref| / L_white per patch: L the luminance of a radiosity (n, 3) on the
    reference's patches, L_white the luminance that the reference's exposure shows near
    white (the bright end of the lit surfaces, not a lamp). ``pictured``: both luminances
    first clipped at the picture's white (1 / exposure), above which a picture shows no
    difference."""
    exposure = auto_exposure(reference.patches, reference.radiosity)
    mine, theirs = np.asarray(radiosity) @ LUMINANCE, reference.radiosity @ LUMINANCE
    if pictured:
        mine, theirs = np.minimum(mine, 1 / exposure), np.minimum(theirs, 1 / exposure)
    return np.abs(mine - theirs) / (KEY / exposure)


def luminance_error(radiosity: np.ndarray, reference: Solution) -> tuple[float, float, float]:
    """(area-weighted RMS, max, RMS as pictured) over the patches of |L - L_ref| / L_white
    (as pictured: both clipped at the picture's white first; see :func:`luminance_errors`).

    Parameters
    ----------
    radiosity : (n, 3) float
        On the reference's patches.
    reference : Solution
    """
    areas = reference.patches.areas
    rms = lambda e: float(np.sqrt(areas @ e ** 2 / areas.sum()))
    errors = luminance_errors(radiosity, reference)
    return rms(errors), float(errors.max()), rms(luminance_errors(radiosity, reference, True))
