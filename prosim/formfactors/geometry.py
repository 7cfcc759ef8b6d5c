"""Per-patch data the pairwise methods share, built once per set of patches and cached."""
from __future__ import annotations

import weakref

import numpy as np

from ..records import Patches
from .base import cached_on
from .sampling import sample_points


class PatchGeometry:
    """What pair tests and integrals look up per patch.

    Attributes
    ----------
    polygons : (n, 4, 3) float
        Corners (a triangle repeats its third).
    coordinates : (3, 4, n) float
        The same, coordinate and corner first: numpy works far faster along long rows than
        across short last axes, so per-pair work over corners uses this.
    offsets : (n,) float
        Each plane's normal . centroid.
    radius : (n,) float
        The largest distance of a corner from the centroid.
    low, high : (n, 3) float
        Bounding box corners.
    scale : float
        The scene's size (the longest side of its bounding box).
    eps : float
        A length far below any feature: 1e-12 of the scene's size.
    """

    def __init__(self, patches: Patches):
        self._patches = weakref.ref(patches)
        self.polygons = patches.polygons()
        self.coordinates = np.ascontiguousarray(self.polygons.transpose(2, 1, 0))
        self.offsets = np.einsum("nx,nx->n", patches.normals, patches.centroids)
        self._normals = np.ascontiguousarray(patches.normals.T)
        self.radius = np.linalg.norm(self.polygons - patches.centroids[:, None], axis=2).max(axis=1)
        self.low, self.high = self.polygons.min(axis=1), self.polygons.max(axis=1)
        self.scale = float(np.ptp(patches.vertices, axis=0).max())
        self.eps = 1e-12 * self.scale
        self._rules = {}

    def rule(self, order: int):
        """Gauss points of this order on every patch, relative to its centroid (n, p, 3),
        the same as -2 times their transposes (n, 3, p) for matrix products, their squared
        lengths (n, p), and their weights times the patch's area (n, p)."""
        if order not in self._rules:
            patches = self._patches()
            points, weights = sample_points(patches, np.arange(patches.n), order)
            points = points - patches.centroids[:, None]
            self._rules[order] = (points, np.ascontiguousarray(-2 * points.transpose(0, 2, 1)),
                                  (points * points).sum(axis=2), weights * patches.areas[:, None])
        return self._rules[order]

    def heights(self, patches: Patches, of: np.ndarray, over: np.ndarray, back=False) -> np.ndarray:
        """(4, b) signed heights of the corners of patches ``of`` over the planes of patches
        ``over`` (turned round where ``back``)."""
        c, n = self.coordinates[:, :, of], self._normals[:, over]
        h = c[0] * n[0] + c[1] * n[1] + c[2] * n[2] - self.offsets[over]
        return -h if back else h


def patch_geometry(patches: Patches) -> PatchGeometry:
    """The (cached) PatchGeometry of ``patches``."""
    return cached_on(patches, "patch geometry", PatchGeometry)
