"""``hybrid``: Baum, Rushmeier & Winget (1989), hemicube visibility with analytic form factors.

The hemicube's error is worst for patches close to each other (its centre-point and
finite-cell assumptions fail there), and there the exact point-to-polygon factor is cheap.
So, from sample points of each patch:

* close pairs (centres nearer than ``switch_ratio`` times the larger patch size): the inner
  integral is done analytically (Lambert's formula), weighted by the visible fraction of the
  other patch: 1 where shadow rays to its centre and corners are all clear, else what the
  point's hemicube item buffer reports (cells hitting it over the exact unoccluded factor);
* distant pairs: the plain hemicube.

Parameters
----------
resolution : int, default 64 (16 with PROSIM_QUICK=1)
    Hemicube cells along the top face.
sample_order : int, default 1
    k x k Gauss points on the patch (0 or 1: the centre only).
switch_ratio : float, default 2.0
    Pairs closer than this many patch sizes (square root of the larger area) are close.
rotate : bool, default False
seed : int, default 0

Accuracy (declared): close pairs as accurate as the sample points' quadrature (Gauss, fast)
and the visibility estimate; distant pairs as the hemicube. Rows no longer sum to 1 exactly:
within 2e-2 at the defaults in a closed scene, less with more sample points (the close pairs'
point quadrature does not match the hemicube's cells exactly).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ..bounds import FLAG, SEED, Knob
from ..quick import quick
from .base import Declared, FormFactorMethod
from .hemicube import RESOLUTION, SAMPLE_ORDER, hemicube_rows, hemicube_work
from .polygons import point_to_polygon
from .sampling import sample_points
from .visibility import Visibility


@dataclass(frozen=True)
class Hybrid(FormFactorMethod):
    resolution: int = field(default_factory=lambda: 16 if quick() else 64)
    sample_order: int = 1
    switch_ratio: float = 2.0
    rotate: bool = False
    seed: int = 0

    name: ClassVar[str] = "hybrid"
    handles_occlusion: ClassVar[bool] = True
    compare_settings: ClassVar[tuple[dict, ...]] = (
        {"resolution": 32}, {"resolution": 64}, {"resolution": 64, "switch_ratio": 1.0},
        {"resolution": 64, "switch_ratio": 4.0})
    compare_quick_settings: ClassVar[tuple[dict, ...]] = ({"resolution": 16},)
    bench_settings: ClassVar[tuple[dict, ...]] = (
        {"resolution": 64}, {"resolution": 64, "sample_order": 2})
    cost_family: ClassVar[str] = "hemicube"        # casts from each patch
    declared: ClassVar[Declared] = Declared(
        accurate_knobs={"resolution": 128, "sample_order": 3}, accurate_error=2e-3,
        row_sum_error=2e-2,     # the close pairs' point quadrature is not the cells'
        back_error=0.05, sampled_knobs={"sample_order": 4})
    knobs: ClassVar[dict[str, Knob]] = {
        "resolution": RESOLUTION, "sample_order": SAMPLE_ORDER, "rotate": FLAG, "seed": SEED,
        "switch_ratio": Knob(0, 1000, why="a distance in patch sizes; 0: plain hemicube")}
    work_rates: ClassVar[dict[str, float]] = {"rays": 1.6e6}      # the hemicube's

    def declared_error(self) -> float:
        """About a hemicube cell's delta form factor (distant pairs are the hemicube's)."""
        return 1.5 / self.resolution ** 2

    def work(self, patches, rows):
        """The hemicube's (the close pairs' point integrals add less)."""
        return hemicube_work(patches, rows, self.resolution, self.sample_order)

    def _rows(self, patches, rows):
        return self._hybrid_rows(patches, rows, facing=1.0)

    def _back_rows(self, patches, rows):
        return self._hybrid_rows(patches, rows, facing=-1.0)

    def _hybrid_rows(self, patches, rows, facing):
        per_point, weights, counts = hemicube_rows(
            patches, rows, self.resolution, self.sample_order, self.rotate, self.seed,
            facing=facing, per_point=True)
        out = np.einsum("bpn,bp->bn", per_point, weights)
        size = np.sqrt(patches.areas)
        gap = np.linalg.norm(patches.centroids[rows][:, None] - patches.centroids[None], axis=2)
        close = gap < self.switch_ratio * np.maximum(size[rows][:, None], size[None, :])
        close[np.arange(len(rows)), rows] = False
        r, j = np.nonzero(close)
        if len(r):
            points, _ = sample_points(patches, rows, self.sample_order)
            p = points.shape[1]
            x = points[r].reshape(-1, 3)                                 # (pairs * p, 3)
            normal = facing * np.repeat(patches.normals[rows][r], p, axis=0)
            polygon = np.repeat(patches.polygons(j), p, axis=0)
            exact = point_to_polygon(x, normal, polygon).reshape(len(r), p)
            seen = per_point[r, :, j]
            with np.errstate(divide="ignore", invalid="ignore"):
                visible = np.where(exact > 0, np.clip(seen / exact, 0, 1), 0.0)
            # the cell counts alias (a few per cent either way): where shadow rays to the
            # other patch's centre and corners are all clear, it is wholly visible
            clear = wholly_visible(patches, x, normal, j, p, facing)
            visible = np.where(clear, 1.0, visible)
            counts["shadow rays"] = int(clear.size * 5)
            out[r, j] = (weights[r] * exact * visible).sum(axis=1)
            counts["analytic pairs"] = len(r)
        return out, counts


def wholly_visible(patches, points, normals, j, p, facing):
    """(pairs, p) bool: the centre and the (slightly inset) corners of patch j are all in
    plain view of each point."""
    return visible_fraction(patches, points, normals, j, p, facing) == 1.0


def visible_fraction(patches, points, normals, j, p, facing):
    """(pairs, p) float: the share of patch j's centre and (slightly inset) corners in
    plain view of each point (0, 1/5 ... 1; a triangle's third corner counts twice)."""
    vis = Visibility.of(patches)
    poly = patches.polygons(j)
    centre = patches.centroids[j][:, None, :]
    targets = np.concatenate([centre, poly + 1e-3 * (centre - poly)], axis=1)  # (pairs, 5, 3)
    targets = targets + vis.offset * patches.normals[j][:, None, :]
    targets = np.repeat(targets, p, axis=0)                                  # (pairs * p, 5, 3)
    origins = points + vis.offset * normals
    clear = vis.unblocked(np.repeat(origins, 5, axis=0), targets.reshape(-1, 3),
                          through_back_faces=facing < 0)
    return clear.reshape(-1, p, 5).mean(axis=2)
