"""``hemicube``: Cohen & Greenberg (1985), the hemicube.

Half a cube of side 2 is set over a point of the patch, its faces cut into cells; each cell
carries its *delta form factor*, the form factor from the point to the cell, and the item
buffer records which patch each cell sees first. Summing the delta form factors of the cells
that see patch j gives F_ij. Here the item buffer is filled by one Embree ray through the
centre of each cell (the depth test is the ray's first hit), and the delta form factors are
the exact point-to-square factors (Lambert's formula), so they sum to exactly 1 where the
original's cell-centre approximation sums to about 1.

Parameters
----------
resolution : int, default 64 (16 with PROSIM_QUICK=1)
    Cells along a side of the top face (the side faces have resolution / 2 rows).
sample_order : int, default 0
    0: one hemicube at the patch centre (the original). k >= 1: k x k Gauss points on the
    patch (1 is the centre again), each with its own hemicube, weighted by area: the fix
    for patches close to each other (the centre-point assumption fails there).
rotate : bool, default False
    Turn each hemicube by a random angle about the normal (the fix for aliasing).
seed : int, default 0
    Seed of the rotations.

Accuracy (declared): the error falls as resolution^-2 for distant patches (cell size), and
the centre-point error (two unit squares at unit distance: 0.2395 instead of 0.19982)
falls as sample_order^-2; rows sum to 1 in a closed scene by construction (to rounding).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import ClassVar

import numpy as np

from ..bounds import FLAG, SEED, Knob
from ..quick import quick
from .base import Declared, FormFactorMethod
from .polygons import point_to_polygon
from .sampling import sample_points, tangent_frames
from .visibility import Visibility

RAYS_PER_BATCH = 1 << 20
RESOLUTION = Knob(2, 2048, even=True, why="cells along the top face; at 2048 a cell's delta "
                  "form factor is 4e-7, finer than any mesh, and one hemicube is 12.6 million cells")
SAMPLE_ORDER = Knob(0, 16, integer=True, why="0: the centre; k: k x k Gauss points a patch")
BYTES_PER_RAY = 96         # origins, directions, hits and masks of one batch


def hemicube_work(patches, rows: int, resolution: int, sample_order: int) -> dict:
    """Rays of ``rows`` rows (3 resolution^2 cells a point), and the bytes of one batch."""
    points = max(1, sample_order) ** 2
    per_row = points * 3 * resolution ** 2
    block = min(rows, 64)                      # the rows of one block share its (b, p, n) sums
    return {"rays": float(rows) * per_row,
            "bytes": min(rows * per_row, max(RAYS_PER_BATCH, per_row)) * BYTES_PER_RAY
            + 8 * block * points * patches.n}


@lru_cache(maxsize=8)
def hemicube_cells(resolution: int):
    """Directions (c, 3) through the cell centres (local frame, z = normal) and their exact
    delta form factors (c,), summing to 1."""
    edges = np.linspace(-1, 1, resolution + 1)
    side = np.linspace(0, 1, resolution // 2 + 1)
    squares = []
    for a in range(resolution):
        for b in range(resolution):
            x0, x1, y0, y1 = edges[a], edges[a + 1], edges[b], edges[b + 1]
            squares.append([[x0, y0, 1], [x0, y1, 1], [x1, y1, 1], [x1, y0, 1]])
    for axis, sign in ((0, 1), (0, -1), (1, 1), (1, -1)):
        for a in range(resolution):
            for b in range(resolution // 2):
                u0, u1, z0, z1 = edges[a], edges[a + 1], side[b], side[b + 1]
                corners = np.array([[u0, z0], [u1, z0], [u1, z1], [u0, z1]])
                sq = np.zeros((4, 3))
                sq[:, axis] = sign
                sq[:, 1 - axis] = corners[:, 0]
                sq[:, 2] = corners[:, 1]
                squares.append(sq)
    squares = np.array(squares, dtype=float)
    # each square counter-clockwise seen from the origin (its normal pointing back at it)
    normal = np.cross(squares[:, 1] - squares[:, 0], squares[:, 2] - squares[:, 0])
    centre = squares.mean(axis=1)
    flip = np.einsum("cx,cx->c", normal, centre) > 0
    squares[flip] = squares[flip, ::-1]
    n = len(squares)
    delta = point_to_polygon(np.zeros((n, 3)), np.tile([0.0, 0, 1], (n, 1)), squares)
    directions = centre / np.linalg.norm(centre, axis=1)[:, None]
    return directions, delta


@dataclass(frozen=True)
class Hemicube(FormFactorMethod):
    resolution: int = field(default_factory=lambda: 16 if quick() else 64)
    sample_order: int = 0
    rotate: bool = False
    seed: int = 0

    name: ClassVar[str] = "hemicube"
    handles_occlusion: ClassVar[bool] = True
    sums_into_columns: ClassVar[bool] = True
    compare_settings: ClassVar[tuple[dict, ...]] = (
        {"resolution": 16}, {"resolution": 32}, {"resolution": 64}, {"resolution": 128},
        {"resolution": 64, "sample_order": 2})
    compare_quick_settings: ClassVar[tuple[dict, ...]] = (
        {"resolution": 8}, {"resolution": 16}, {"resolution": 32})
    bench_settings: ClassVar[tuple[dict, ...]] = (
        {"resolution": 32}, {"resolution": 64}, {"resolution": 64, "sample_order": 2})
    cost_family: ClassVar[str] = "hemicube"        # casts from each patch
    declared: ClassVar[Declared] = Declared(
        accurate_knobs={"resolution": 128, "sample_order": 3}, accurate_error=2e-3,
        row_sum_error=1e-12, back_error=0.05, sampled_knobs={"sample_order": 4})
    knobs: ClassVar[dict[str, Knob]] = {"resolution": RESOLUTION, "sample_order": SAMPLE_ORDER,
                                        "rotate": FLAG, "seed": SEED}
    # measured: room, 2725 patches, resolution 64, on the benches' 2-core machine
    work_rates: ClassVar[dict[str, float]] = {"rays": 1.6e6}

    def declared_error(self) -> float:
        """About a hemicube cell's delta form factor."""
        return 1.5 / self.resolution ** 2

    def work(self, patches, rows):
        return hemicube_work(patches, rows, self.resolution, self.sample_order)

    def _rows(self, patches, rows, columns=None):
        return hemicube_rows(patches, rows, self.resolution, self.sample_order, self.rotate,
                             self.seed, facing=1.0, columns=columns)

    def _back_rows(self, patches, rows, columns=None):
        """The hemicube set behind the patch (Rushmeier & Torrance 1987)."""
        return hemicube_rows(patches, rows, self.resolution, self.sample_order, self.rotate,
                             self.seed, facing=-1.0, columns=columns)


def hemicube_rows(patches, rows, resolution, sample_order, rotate, seed, facing,
                  per_point=False, columns=None):
    """(len(rows), n) form factors by hemicubes over sample points of the given patches;
    ``facing`` = -1 puts the hemicubes behind the patches (transmission). With
    ``per_point``, the (len(rows), p, n) factors of each sample point, unweighted, and the
    points' weights (len(rows), p). ``columns`` (n,) int: the column each patch's cells add
    to instead of its own, n' = columns.max() + 1 of them (elements summed into their
    patches, without rows as long as all the elements)."""
    vis = Visibility.of(patches)
    directions, delta = hemicube_cells(resolution)
    points, weights = sample_points(patches, rows, sample_order)
    b, p = weights.shape
    angles = None
    if rotate:
        angles = np.random.default_rng([seed, 0x6865]).uniform(0, 2 * np.pi, patches.n)[rows]
    frames = tangent_frames(facing * patches.normals[rows], angles)          # (b, 3, 3)
    columns = np.arange(patches.n) if columns is None else np.asarray(columns)
    out = np.zeros((b, p, int(columns.max()) + 1))
    start_rays = vis.rays
    per_row = p * len(directions)
    step = max(1, RAYS_PER_BATCH // per_row)
    for k in range(0, b, step):
        sl = slice(k, k + step)
        world = np.einsum("cl,blx->bcx", directions, frames[sl])            # (b', c, 3)
        origins = points[sl] + vis.offset * facing * patches.normals[rows[sl]][:, None, :]
        o = np.repeat(origins, len(directions), axis=1).reshape(-1, 3)
        d = np.tile(world, (1, p, 1)).reshape(-1, 3)
        hit = vis.first_patch(o, d, through_back_faces=facing < 0).reshape(len(world), p, len(directions))
        w = np.broadcast_to(delta[None, None, :], hit.shape)
        row_index = np.broadcast_to(np.arange(len(world))[:, None, None], hit.shape)
        point_index = np.broadcast_to(np.arange(p)[None, :, None], hit.shape)
        ok = (hit >= 0) & (hit != rows[sl][:, None, None])
        np.add.at(out[sl], (row_index[ok], point_index[ok], columns[hit[ok]]), w[ok])
    counts = {"rays": vis.rays - start_rays, "cells": len(directions) * p * b}
    if per_point:
        return out, weights, counts
    return np.einsum("bpn,bp->bn", out, weights), counts
