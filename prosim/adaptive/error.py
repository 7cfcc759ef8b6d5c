"""How far an adaptive mesh's light is from a finer one's (``prosim bench adaptive``)."""
from __future__ import annotations

import numpy as np

from ..errors import MeshError
from ..patches.hierarchy import Hierarchy
from ..patches.smoothing import shaded_values
from ..photometry import LUMINANCE


def mesh_error(tree: Hierarchy, radiosity: np.ndarray, reference: Hierarchy,
               reference_radiosity: np.ndarray, shading: str = "flat",
               clip: float | None = None) -> tuple[float, float]:
    """RMS and max error of the elements' radiosity against a finer ``reference`` (a
    hierarchy of the same patches split wherever ``tree`` is), at the reference's element
    centres.

    ``shading="flat"``: each element's radiosity held constant over it (the patch
    radiosity); ``"gouraud"``: interpolated from its vertices, as the picture shows it.
    Errors are luminance differences (both luminances first clipped at ``clip`` if given:
    a picture's white, above which it shows no difference) over the reference's area-mean
    luminance of the surfaces that do not emit; RMS is area-weighted over the reference's
    elements.

    Parameters
    ----------
    radiosity : (m, 3) float
        On ``tree.leaves``.
    reference_radiosity : (m', 3) float
        On ``reference.leaves``.
    """
    owner = tree.locate(reference)
    fine = reference.elements()
    if shading == "flat":
        values = np.asarray(radiosity)[owner]
    elif shading == "gouraud":
        values = shaded_values(tree.elements(), radiosity, owner, fine.centroids)
    else:
        raise MeshError(f"mesh_error: shading is {shading!r}; give 'flat' or 'gouraud'")
    clip = np.inf if clip is None else clip
    difference = np.minimum(values @ LUMINANCE, clip) - \
        np.minimum(reference_radiosity @ LUMINANCE, clip)
    dark = fine.emission.max(axis=1) == 0
    scale = (fine.areas[dark] @ (reference_radiosity[dark] @ LUMINANCE)) / fine.areas[dark].sum()
    rms = np.sqrt(fine.areas @ difference ** 2 / fine.areas.sum())
    return float(rms / scale), float(np.abs(difference).max() / scale)
