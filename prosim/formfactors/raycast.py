"""``raycast``: area-to-area Monte Carlo with ray-cast visibility (Wallace et al. 1989 style).

For every pair of patches that face each other, ``samples`` jittered stratified point pairs
(one point on each patch) are joined by rays through the scene (Embree); each ray says
whether its two points see each other. That gives partial occlusion, never all or nothing.
Two estimators:

* ``"visibility"`` (default): the exact unoccluded factor (``analytic``) times the visible
  fraction of the pair, each ray weighted by the form-factor kernel at its two points
  (a ratio estimator). Exact where nothing blocks; where something does, the error is
  that of the visible fraction, ~ samples^-1/2 (the two patches' strata are paired at
  random, so the pairs are not stratified in the four dimensions of the pair).
* ``"wallace"``: the plain Monte Carlo estimate of the double area integral, with Wallace's
  disc approximation A_j / (pi r^2 + A_j / samples) for each sample, as in the paper. Biased
  for patches that are close compared with their size; shown for teaching.

Parameters
----------
samples : int, default 16 (4 with PROSIM_QUICK=1)
    Ray pairs per patch pair (rounded up to a square of strata).
estimator : {"visibility", "wallace"}
seed : int, default 0

Reciprocity holds exactly: each pair is sampled once, and visibility is symmetric.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ..quick import quick
from .analytic import unoccluded_exchange
from ..bounds import SEED, Knob
from .base import Declared, PairwiseMethod
from .polygons import point_to_point
from .sampling import hashed_uniform, stratified_points
from .visibility import Visibility

ESTIMATORS = ("visibility", "wallace")


@dataclass(frozen=True)
class RayCast(PairwiseMethod):
    samples: int = field(default_factory=lambda: 4 if quick() else 16)
    estimator: str = "visibility"
    seed: int = 0

    name: ClassVar[str] = "raycast"
    handles_occlusion: ClassVar[bool] = True
    compare_settings: ClassVar[tuple[dict, ...]] = (
        {"samples": 4}, {"samples": 16}, {"samples": 64})
    compare_quick_settings: ClassVar[tuple[dict, ...]] = ({"samples": 4},)
    bench_settings: ClassVar[tuple[dict, ...]] = ({"samples": 4}, {"samples": 16})
    cost_family: ClassVar[str] = "analytic"        # integrates every pair
    declared: ClassVar[Declared] = Declared(
        accurate_knobs={"samples": 16},            # nothing blocks inside an empty cube
        accurate_error=1e-12, row_sum_error=1e-12, back_error=0.05)
    knobs: ClassVar[dict[str, Knob]] = {
        "samples": Knob(1, 1 << 16, integer=True, why="points a patch for each pair (what a "
                        "batch of pairs needs in memory is checked apart)"),
        "estimator": Knob(choices=ESTIMATORS), "seed": SEED}
    # measured: room, 2725 patches, 16 samples, on the benches' 2-core machine
    work_rates: ClassVar[dict[str, float]] = {"rays": 2.1e5}

    @property
    def exact_unoccluded(self) -> bool:
        """Exact where nothing blocks with the ``"visibility"`` estimator only."""
        return self.estimator == "visibility"

    def work(self, patches, rows):
        """A shadow ray a sample for every pair (fewer: pairs that cannot see each other
        cast none), and the bytes of one batch (about 400 a sample)."""
        pairs = super().work(patches, rows)["pairs"]
        m = int(np.ceil(np.sqrt(self.samples))) ** 2
        return {"pairs": pairs, "rays": pairs * m, "bytes": min(self.pairs_per_batch, pairs) * m * 400}

    def _exchange(self, patches, i, j, back=False):
        """A_i F_ij for pairs i < j (each pair's samples depend only on the pair); with
        ``back``, from the back of each patch i (through it: transmission)."""
        unoccluded, _ = unoccluded_exchange(patches, i, j, back=back)
        out = np.zeros(len(i))
        live = np.flatnonzero(unoccluded > 0)
        if not len(live):
            return out, {"pairs": 0, "rays": 0}
        i, j = i[live], j[live]
        vis = Visibility.of(patches)
        # samples are a fixed function of (seed, i, j): rows and matrix agree exactly
        m = int(np.ceil(np.sqrt(self.samples))) ** 2
        k = np.arange(m)[None, :, None]
        axis = np.arange(4)[None, None, :]
        jitter = hashed_uniform(self.seed, int(back), i[:, None, None], j[:, None, None], k, axis)
        x, wx = stratified_points(patches, i, jitter[..., :2])
        # the strata of j in another order, so paired samples do not line up
        order = np.argsort(hashed_uniform(self.seed + 1, i[:, None], j[:, None], k[..., 0]), axis=1)
        y, wy = stratified_points(patches, j, jitter[..., 2:])
        y, wy = np.take_along_axis(y, order[..., None], 1), np.take_along_axis(wy, order, 1)
        ni, nj = patches.normals[i][:, None, :], patches.normals[j][:, None, :]
        if back:
            ni = -ni
        origins = x + vis.offset * ni
        targets = y + vis.offset * nj
        seen = vis.unblocked(origins.reshape(-1, 3), targets.reshape(-1, 3),
                             through_back_faces=back).reshape(len(i), m)
        kernel = point_to_point(x, np.broadcast_to(ni, x.shape), y, np.broadcast_to(nj, y.shape))
        weight = wx * wy * kernel
        if self.estimator == "visibility":
            total = weight.sum(axis=1)
            fraction = np.where(total > 0, (weight * seen).sum(axis=1) / np.where(total > 0, total, 1), 1.0)
            out[live] = unoccluded[live] * fraction
        else:
            d2 = np.einsum("bpx,bpx->bp", y - x, y - x)
            cos = kernel * math.pi * d2  # cos_i cos_j
            area_j = patches.areas[j][:, None]
            per_sample = cos * area_j / (math.pi * d2 + area_j / m)
            out[live] = patches.areas[i] * (wx * seen * per_sample).sum(axis=1)
        return out, {"pairs": len(i), "rays": int(seen.size)}
