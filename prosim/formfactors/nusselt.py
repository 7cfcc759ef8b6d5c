"""``nusselt``: the Nusselt analog, done numerically (Malley 1988).

Nusselt's analog: project patch j onto the unit hemisphere over a point of patch i, then
straight down onto the hemisphere's base disc; the fraction of the disc the shadow covers
is the point's form factor to j. Numerically: stratified points on the disc, lifted to the
hemisphere, are directions with a cosine distribution; a ray cast along each says which
patch it meets first, and the share of rays that meet j is the factor (occlusion included).
Averaged over sample points of patch i, it is F_ij.

``nusselt_projection`` draws the analog for the lessons: a polygon's outline projected on the
hemisphere and on the disc.

Parameters
----------
points : int, default 4 (1 with PROSIM_QUICK=1)
    Sample points per patch: a k x k Gauss rule on the patch (rounded up to a square; 1 is
    the centre).
rays : int, default 1024 (256 with PROSIM_QUICK=1)
    Disc samples per point (rounded up to a square of strata).
seed : int, default 0

Accuracy (declared): the error of an entry falls as rays^-3/4 (stratified directions); the
points are a Gauss rule, so the variation over the patch converges fast where it is smooth
(slowly next to a shared edge, where the point factor has a log singularity). Rows sum to 1 in a closed scene: every ray
meets something.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ..bounds import SEED, Knob
from ..quick import quick
from .base import Declared, FormFactorMethod
from .sampling import hashed_uniform, sample_points, tangent_frames
from .visibility import Visibility

RAYS_PER_BATCH = 1 << 20


def concentric_disc(u: np.ndarray, v: np.ndarray):
    """Shirley & Chiu's concentric map of the unit square onto the unit disc (area-preserving,
    so stratified squares stay stratified)."""
    a, b = 2 * u - 1, 2 * v - 1
    first = np.abs(a) > np.abs(b)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(first, a, b)
        phi = np.where(first, np.pi / 4 * b / np.where(a != 0, a, 1),
                       np.pi / 2 - np.pi / 4 * a / np.where(b != 0, b, 1))
    r = np.where((a == 0) & (b == 0), 0.0, r)
    return r * np.cos(phi), r * np.sin(phi)


@dataclass(frozen=True)
class Nusselt(FormFactorMethod):
    points: int = field(default_factory=lambda: 1 if quick() else 4)
    rays: int = field(default_factory=lambda: 256 if quick() else 1024)
    seed: int = 0

    name: ClassVar[str] = "nusselt"
    handles_occlusion: ClassVar[bool] = True
    compare_settings: ClassVar[tuple[dict, ...]] = (
        {"points": 1, "rays": 1024}, {"points": 4, "rays": 256}, {"points": 4, "rays": 1024},
        {"points": 4, "rays": 4096})
    compare_quick_settings: ClassVar[tuple[dict, ...]] = ({"points": 1, "rays": 256},)
    bench_settings: ClassVar[tuple[dict, ...]] = (
        {"points": 1, "rays": 1024}, {"points": 4, "rays": 1024})
    cost_family: ClassVar[str] = "hemicube"        # casts from each patch
    tuning_ranges: ClassVar[dict[str, tuple[int, int]]] = {"points": (1, 16), "rays": (64, 8192)}
    declared: ClassVar[Declared] = Declared(
        accurate_knobs={"points": 64, "rays": 1024}, accurate_error=2e-2,
        row_sum_error=1e-12, back_error=0.05, sampled_knobs={"points": 16})
    knobs: ClassVar[dict[str, Knob]] = {
        "points": Knob(1, 1024, integer=True, why="a 32 x 32 Gauss rule on each patch"),
        "rays": Knob(1, 1 << 20, integer=True, why="rays a point; one batch of rays is "
                     "2^20 of them"),
        "seed": SEED}
    # measured: room, 2725 patches, 4 points, 1024 rays, on the benches' 2-core machine
    work_rates: ClassVar[dict[str, float]] = {"rays": 6.8e5}

    def declared_error(self) -> float:
        """The stratified rays' rays^-3/4, twice (for the reciprocal pair)."""
        return 2 * self.rays ** -0.75

    def work(self, patches, rows):
        """Rays, and the bytes of one batch (about 160 a ray)."""
        per_row = int(np.ceil(np.sqrt(self.points))) ** 2 * int(np.ceil(np.sqrt(self.rays))) ** 2
        return {"rays": float(rows) * per_row,
                "bytes": min(rows * per_row, max(RAYS_PER_BATCH, per_row)) * 160
                + 8 * min(rows, 64) * patches.n}

    def _rows(self, patches, rows):
        return nusselt_rows(patches, rows, self.points, self.rays, self.seed, facing=1.0)

    def _back_rows(self, patches, rows):
        return nusselt_rows(patches, rows, self.points, self.rays, self.seed, facing=-1.0)


def nusselt_rows(patches, rows, points, rays, seed, facing):
    """(len(rows), n) factors from cosine-distributed rays over stratified points;
    ``facing`` = -1 samples the hemisphere behind the patches (transmission)."""
    vis = Visibility.of(patches)
    order = int(np.ceil(np.sqrt(points)))
    p = order * order
    m = int(np.ceil(np.sqrt(rays))) ** 2
    side = facing * patches.normals[rows]
    # the points: Gauss quadrature on the patch (the centre for one); the randomness is in
    # the directions only (random points near a shared edge would add needless variance)
    x, w = sample_points(patches, rows, order)
    out = np.zeros((len(rows), patches.n))
    start_rays = vis.rays
    step = max(1, RAYS_PER_BATCH // (p * m))
    cell = np.arange(m)
    s = int(round(np.sqrt(m)))
    for lo in range(0, len(rows), step):
        sl = slice(lo, lo + step)
        r = rows[sl]
        # stratified disc samples, a fresh jitter for every point of every patch
        jit = hashed_uniform(seed, 0xD15C, int(facing < 0), r[:, None, None, None],
                             np.arange(p)[None, :, None, None],
                             cell[None, None, :, None], np.arange(2)[None, None, None, :])
        dx, dy = concentric_disc((cell // s + jit[..., 0]) / s, (cell % s + jit[..., 1]) / s)
        dz = np.sqrt(np.maximum(0.0, 1 - dx * dx - dy * dy))          # lift to the hemisphere
        frames = tangent_frames(side[sl])                                # (b, 3, 3)
        local = np.stack([dx, dy, dz], axis=-1)                           # (b, p, m, 3)
        world = np.einsum("bpml,blx->bpmx", local, frames)
        origins = x[sl] + vis.offset * side[sl][:, None, :]
        o = np.broadcast_to(origins[:, :, None, :], world.shape).reshape(-1, 3)
        hit = vis.first_patch(o, world.reshape(-1, 3),
                              through_back_faces=facing < 0).reshape(world.shape[:3])
        weight = np.broadcast_to((w[sl] / m)[:, :, None], hit.shape)
        row_index = np.broadcast_to(np.arange(len(r))[:, None, None], hit.shape)
        ok = (hit >= 0) & (hit != r[:, None, None])
        np.add.at(out[sl], (row_index[ok], hit[ok]), weight[ok])
    return out, {"rays": vis.rays - start_rays}


def nusselt_projection(point, normal, polygon, segments: int = 32):
    """The Nusselt analog of one polygon seen from a point, for pictures.

    Parameters
    ----------
    point, normal : (3,) float
        The differential area (the hemisphere is centred on it, its pole along ``normal``).
    polygon : (k, 3) float
    segments : int
        Points per edge of the outline.

    Returns
    -------
    on_hemisphere : (k * segments, 3) float
        The outline projected on the unit hemisphere (world coordinates, centred on
        ``point``; the part below the horizon clipped to it).
    on_disc : (k * segments, 2) float
        The same outline dropped onto the base disc, in the disc's (t1, t2) coordinates.
        Its area over pi is the point-to-polygon form factor (``point_to_polygon``).
    frame : (3, 3) float
        The rows t1, t2, n of the disc's frame.
    """
    point, normal = np.asarray(point, float), np.asarray(normal, float)
    polygon = np.asarray(polygon, float)
    t = np.linspace(0, 1, segments, endpoint=False)
    nxt = np.roll(polygon, -1, axis=0)
    outline = (polygon[:, None, :] + t[None, :, None] * (nxt - polygon)[:, None, :]).reshape(-1, 3)
    frame = tangent_frames(normal[None])[0]
    local = (outline - point) @ frame.T
    local[:, 2] = np.maximum(local[:, 2], 0.0)        # below the horizon: onto the rim
    local /= np.linalg.norm(local, axis=1)[:, None]
    return point + local @ frame, local[:, :2], frame
