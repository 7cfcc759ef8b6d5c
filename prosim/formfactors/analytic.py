"""``analytic``: exact unoccluded form factors between planar polygons.

Every pair of patches is clipped to the part of each in front of the other, then integrated
in closed form: the double contour integral (Sparrow 1963; the polygon-to-polygon form of
Schroeder & Hanrahan 1993) with the inner integral elementary and the outer one graded
Gauss-Legendre quadrature, accurate also for patches that share an edge or a vertex. Pairs
far apart compared with their size are integrated as the kernel itself, by a Gauss product
rule on both patches, wherever its error bound (below) is under ``tol``: there the contour
terms cancel to a few digits, and the kernel is several times cheaper. See
:mod:`prosim.formfactors.polygons`.

It ignores occlusion: in a scene where something stands between two patches it gives what
they would exchange without it (row sums then exceed 1). It is the reference the other
methods are judged against.

Parameters
----------
tol : float, default 1e-12
    Absolute error allowed in each entry from the kernel quadrature. An order-m product rule
    is used for a pair whose centres are ``ratio`` times their larger diameter apart when
    ``KERNEL_BOUND * (2 ratio)^(-2m) * A / (pi d^2)`` (the relative error bound, measured on
    the cube's pairs, times an upper bound of the entry) is below ``tol``.

The kernel rule's errors have one sign, so a row of n such entries may be off by up to
n x ``tol``: keep the default where row sums matter to 1e-10.

Accuracy (declared; tested against Howell's closed forms and the rectilinear closed form):
1e-9 relative on ordinary configurations (or ``tol`` absolute, whichever is larger), 1e-6 at the extremes (plates 1e-3
and 1e3 widths apart, 1000:1 strips, shared edges, nearly coplanar). Reciprocity
A_i F_ij = A_j F_ji holds to rounding: each pair is computed once.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ..bounds import Knob
from .base import Declared, PairwiseMethod
from .geometry import patch_geometry
from .polygons import TARGET_DIGITS, clip_to_front, polygon_to_polygon

KERNEL_ORDERS = (2, 3, 4)   # Gauss product rules for far pairs (order 5 costs more than the contour)
TOL = Knob(0, 1e-3, why="an absolute error per entry; 0: the contour integral everywhere")
KERNEL_BOUND = 4.0          # relative error <= KERNEL_BOUND (2 ratio)^(-2 m): 2.4 measured


@dataclass(frozen=True)
class Analytic(PairwiseMethod):
    tol: float = 1e-12

    name: ClassVar[str] = "analytic"
    compare_settings: ClassVar[tuple[dict, ...]] = ({},)
    compare_quick_settings: ClassVar[tuple[dict, ...]] = ({},)
    bench_settings: ClassVar[tuple[dict, ...]] = ({}, {"tol": 1e-9})
    cost_family: ClassVar[str] = "analytic"        # integrates every pair
    declared: ClassVar[Declared] = Declared(accurate_knobs={}, accurate_error=1e-12,
                                            row_sum_error=1e-12, back_error=1e-12)
    knobs: ClassVar[dict[str, Knob]] = {"tol": TOL}
    # measured: room, 2725 patches, on the benches' 2-core machine
    work_rates: ClassVar[dict[str, float]] = {"pairs": 8.4e4}

    @property
    def exact_unoccluded(self) -> bool:
        """Exact for every pair (to ``tol``): it sees no occlusion."""
        return True

    def _exchange(self, patches, i, j, back=False):
        values, seen = unoccluded_exchange(patches, i, j, self.tol, back=back)
        return values, {"pairs": seen}


def unoccluded_exchange(patches, i, j, tol=1e-12, back=False, whole=None,
                        digits=TARGET_DIGITS):
    """A_i F_ij for pairs of distinct patches, ignoring occlusion, and how many pairs see
    each other.

    Parameters
    ----------
    patches : Patches
    i, j : (b,) int
    tol : float
        Absolute error allowed per entry where the kernel quadrature replaces the contour
        integral (0: never).
    back : bool
        From the back of patch i (its normal turned round): what a transmitting patch
        sends through itself.
    whole : (b,) bool, optional
        Where the caller already knows that every pair faces and which are wholly in front
        of each other (the second value of :func:`facing`).
    digits : int
        Of the contour integrals (see :func:`prosim.formfactors.polygons.polygon_to_polygon`).

    Returns
    -------
    (b,) float, int
    """
    geo = patch_geometry(patches)
    if whole is None:
        sees, whole = facing(patches, i, j, back)
    else:
        sees = np.ones(len(i), bool)
    out = np.zeros(len(i))
    if not sees.any():
        return out, 0
    idx = np.flatnonzero(sees)
    whole = whole[idx]
    order = np.zeros(len(idx), int)             # 0: contour integral
    if tol > 0:
        order[whole] = _kernel_order(patches, geo, i[idx[whole]], j[idx[whole]], tol)
    for m in KERNEL_ORDERS:
        f = idx[order == m]
        if len(f):
            out[f] = _kernel_exchange(patches, geo, i[f], j[f], m, back)
    near = idx[(order == 0) & whole]
    if len(near):
        out[near] = polygon_to_polygon(_front_polygons(geo, i[near], back), geo.polygons[j[near]],
                                       digits)
    cut = idx[~whole]  # one straddles the other's plane: keep the parts in front
    if len(cut):
        normal_i = -patches.normals[i[cut]] if back else patches.normals[i[cut]]
        a = clip_to_front(_front_polygons(geo, i[cut], back), patches.centroids[j[cut]],
                          patches.normals[j[cut]])
        b = clip_to_front(geo.polygons[j[cut]], patches.centroids[i[cut]], normal_i)
        out[cut] = polygon_to_polygon(a, b, digits)
    return np.maximum(out, 0.0), int(sees.sum())


def _front_polygons(geo, i, back):
    """(b, 4, 3) patches i counter-clockwise about the side they send from."""
    return geo.polygons[i][:, ::-1] if back else geo.polygons[i]


def facing(patches, i, j, back=False):
    """Whether some part of each patch of the pair is in front of the other (of the back
    of i where ``back``): the pairs that exchange anything; and whether each is wholly in
    front of the other. Both (b,) bool."""
    geo = patch_geometry(patches)
    hj = geo.heights(patches, j, i, back)
    hi = geo.heights(patches, i, j)
    sees = (hj.max(axis=0) > geo.eps) & (hi.max(axis=0) > geo.eps)
    whole = (hj.min(axis=0) >= -geo.eps) & (hi.min(axis=0) >= -geo.eps)
    return sees, whole


def _kernel_order(patches, geo, i, j, tol):
    """(b,) int: the cheapest Gauss order whose error bound is under ``tol``, 0 for none."""
    d = np.linalg.norm(patches.centroids[i] - patches.centroids[j], axis=1)
    size = 2 * np.maximum(geo.radius[i], geo.radius[j])
    ratio = d / size
    # an upper bound of the larger entry of the pair, F <= A / (pi (d - r_i - r_j)^2)
    clearance = np.maximum(d - geo.radius[i] - geo.radius[j], 1e-150)
    entry = np.maximum(patches.areas[i], patches.areas[j]) / (math.pi * clearance ** 2)
    out = np.zeros(len(i), int)
    with np.errstate(over="ignore"):     # touching pairs: an infinite bound, never chosen
        for m in KERNEL_ORDERS[::-1]:
            ok = (ratio > 2) & (KERNEL_BOUND * entry * (2 * ratio) ** (-2.0 * m) <= tol)
            out[ok] = m
    return out


def _kernel_exchange(patches, geo, i, j, order, back):
    """A_i F_ij by the order x order Gauss product rule of the kernel on both patches.

    The kernel cos_i cos_j / (pi r^2) at every pair of points is written with dot products,
    so the only (b, p, q) work is r^2 (one batched matrix product of the points extended by
    their squared lengths) and 1 / r^4: far faster than forming the (b, p, q, 3)
    differences. With X, Y the points relative to their own patch's centroid and D = c_j -
    c_i, r = Y - (X - D); the patches being planar (to 1e-9, checked when they are made),
    r cos_i = (Y + D).n_i depends on the point of j alone and r cos_j = (X - D).n_j on the
    point of i alone, so the cosines factor out of the (b, p, q) sum. Only pairs wholly in
    front of each other come here: no cosine is negative.
    """
    points, minus_2t, squares, weights = geo.rule(order)               # (n, p, 3), (n, 3, p), (n, p)
    ni = -patches.normals[i] if back else patches.normals[i]
    nj = patches.normals[j]
    d = patches.centroids[j] - patches.centroids[i]                    # (b, 3)
    x, y = points[i], points[j]
    z = x - d[:, None]                                                 # X - D, (b, p, 3)
    zz = squares[i] - 2 * np.matmul(x, d[:, :, None])[..., 0] + np.einsum("bx,bx->b", d, d)[:, None]
    r2 = np.matmul(z, minus_2t[j])                                     # (b, p, q)
    r2 += zz[:, :, None]
    r2 += squares[j][:, None, :]
    r2 *= r2
    inverse_r4 = np.reciprocal(r2, out=r2)                            # (b, p, q)
    along_i = np.matmul(y, ni[:, :, None])[..., 0] + (d * ni).sum(axis=1)[:, None]   # (b, q)
    along_j = np.matmul(x, nj[:, :, None])[..., 0] - (d * nj).sum(axis=1)[:, None]   # (b, p)
    wi = weights[i] * along_j / math.pi
    wj = weights[j] * along_i
    return np.matmul(wi[:, None, :], np.matmul(inverse_r4, wj[:, :, None]))[:, 0, 0]
