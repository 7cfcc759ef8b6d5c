"""Where the leaves of a solution lie in the emitters' shadows: lit, penumbra or umbra.

A leaf's centroid looks at ``ORDER`` x ``ORDER`` Gauss points of every emitting patch;
each segment whose ends face each other counts by its point's area, the emitter's
emission (max band) and the kernel cos cos / r^2, and the leaf's *direct visibility* is
the share of that count that nothing blocks (shadow rays as the links cast them). Where it
is 1 the leaf is lit, where 0 in umbra, between in penumbra: the shadow edges that
refinement has to resolve. :func:`shadow_mesh` gives each class's leaves and their sizes,
which is how ``prosim bench hierarchical`` shows that the elements are finer in the
shadows under ``room``'s table and around ``angled_boxes``' boxes.
"""
from __future__ import annotations

import numpy as np

from ..formfactors.sampling import sample_points
from ..formfactors.visibility import Visibility
from ..records import Patches
from .links import segment_light

ORDER = 6               # 6 x 6 points on each emitting patch
LIT, UMBRA = 0.99, 0.01  # direct visibility at least / at most this: lit / in umbra
CLASSES = ("lit", "penumbra", "umbra")
CHUNK = 200_000         # segments per batch


def direct_visibility(elements: Patches, patches: Patches, order: int = ORDER) -> np.ndarray:
    """(m,) float: each element's direct visibility of the emitters of ``patches`` (see the
    module docstring); NaN where no emitter's point is in front of it (it faces away).

    Parameters
    ----------
    elements : Patches
        The leaves (``solution.patches``), in the space of ``patches``.
    patches : Patches
        The scene: its emitters are the lights, its patches the occluders.
    """
    emitting = np.flatnonzero(patches.emission.max(axis=1) > 0)
    m = elements.n
    if not len(emitting):
        return np.full(m, np.nan)
    points, weights = sample_points(patches, emitting, order)          # (e, q, 3), (e, q)
    power = (weights * (patches.areas * patches.emission.max(axis=1))[emitting, None]).ravel()
    points = points.reshape(-1, 3)
    normals = np.repeat(patches.normals[emitting], weights.shape[1], axis=0)
    vis = Visibility.of(patches)
    counted, reached = np.zeros(m), np.zeros(m)
    rows = max(1, CHUNK // len(points))
    for lo in range(0, m, rows):
        leaf = np.arange(lo, min(m, lo + rows))
        shape = (len(leaf), len(points), 3)
        got, hit = segment_light(
            np.broadcast_to(elements.centroids[leaf, None, :], shape),
            np.broadcast_to(elements.normals[leaf, None, :], shape),
            np.broadcast_to(points, shape), np.broadcast_to(normals, shape), vis,
            np.broadcast_to(power, shape[:2]))
        counted[leaf], reached[leaf] = got, hit
    return np.where(counted > 0, reached / np.where(counted > 0, counted, 1), np.nan)


def shadow_mesh(elements: Patches, patches: Patches, order: int = ORDER) -> dict:
    """Each class of leaves (lit, penumbra, umbra) by direct visibility, with its sizes.

    Returns
    -------
    dict
        ``visibility`` (m,) float (:func:`direct_visibility`); ``classes`` (m,) int, the
        index into :data:`CLASSES` (-1 where the leaf faces away from every emitter); and
        per class name its ``leaves`` count and ``median area``.
    """
    visibility = direct_visibility(elements, patches, order)
    classes = np.full(elements.n, -1)
    seen = ~np.isnan(visibility)
    classes[seen] = np.where(visibility[seen] >= LIT, 0, np.where(visibility[seen] <= UMBRA, 2, 1))
    figures = {"visibility": visibility, "classes": classes}
    for k, name in enumerate(CLASSES):
        areas = elements.areas[classes == k]
        figures[name] = {"leaves": int(len(areas)),
                         "median area": float(np.median(areas)) if len(areas) else np.nan}
    return figures
