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
import weakref
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .base import FormFactorError, PairwiseMethod
from .polygons import clip_to_front, polygon_to_polygon
from .sampling import sample_points

KERNEL_ORDERS = (2, 3)      # Gauss product rules for far pairs (order 4 costs more than the contour)
KERNEL_BOUND = 4.0          # relative error <= KERNEL_BOUND (2 ratio)^(-2 m): 2.4 measured


@dataclass(frozen=True)
class Analytic(PairwiseMethod):
    tol: float = 1e-12

    name: ClassVar[str] = "analytic"
    exact_unoccluded: ClassVar[bool] = True

    def __post_init__(self):
        if not (isinstance(self.tol, (int, float)) and 0 <= self.tol <= 1e-3):
            raise FormFactorError(f"analytic: tol is {self.tol!r}; give an absolute error per "
                                  "entry between 0 (contour integral everywhere) and 1e-3")

    def _exchange(self, patches, i, j, back=False):
        values, seen = unoccluded_exchange(patches, i, j, self.tol, back=back)
        return values, {"pairs": seen}


def unoccluded_exchange(patches, i, j, tol=1e-12, back=False):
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

    Returns
    -------
    (b,) float, int
    """
    geo = _geometry(patches)
    normals, centroids = patches.normals, patches.centroids
    pi, pj = geo.polygons[i], geo.polygons[j]
    ni = normals[i]
    if back:
        pi, ni = pi[:, ::-1], -ni
    # signed heights of each polygon's corners over the other's plane
    hj = np.einsum("bkx,bx->bk", pj - centroids[i][:, None], ni)
    hi = np.einsum("bkx,bx->bk", pi - centroids[j][:, None], normals[j])
    sees = (hj.max(axis=1) > geo.eps) & (hi.max(axis=1) > geo.eps)
    out = np.zeros(len(i))
    if not sees.any():
        return out, 0
    idx = np.flatnonzero(sees)
    whole = (hj[idx].min(axis=1) >= -geo.eps) & (hi[idx].min(axis=1) >= -geo.eps)
    order = np.zeros(len(idx), int)             # 0: contour integral
    if tol > 0:
        order[whole] = _kernel_order(patches, geo, i[idx[whole]], j[idx[whole]], tol)
    for m in KERNEL_ORDERS:
        f = idx[order == m]
        if len(f):
            out[f] = _kernel_exchange(patches, geo, i[f], j[f], m, back)
    near = idx[(order == 0) & whole]
    if len(near):
        out[near] = polygon_to_polygon(pi[near], pj[near])
    cut = idx[~whole]  # one straddles the other's plane: keep the parts in front
    if len(cut):
        a = clip_to_front(pi[cut], centroids[j[cut]], normals[j[cut]])
        b = clip_to_front(pj[cut], centroids[i[cut]], ni[cut])
        out[cut] = polygon_to_polygon(a, b)
    return np.maximum(out, 0.0), int(sees.sum())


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
    so the only (b, p, q) work is one batched matrix product (far faster than forming the
    (b, p, q, 3) differences). Points are taken relative to patch i's centroid, so r^2 =
    |x|^2 + |y|^2 - 2 x.y does not lose digits far from the origin (r >= the pair's gap).
    """
    points, weights = geo.rule(order)
    origin = patches.centroids[i][:, None, :]
    x, y = points[i] - origin, points[j] - origin
    ni = -patches.normals[i] if back else patches.normals[i]
    nj = patches.normals[j]
    r2 = (np.einsum("bpx,bpx->bp", x, x)[:, :, None] + np.einsum("bqx,bqx->bq", y, y)[:, None, :]
          - 2 * np.matmul(x, y.transpose(0, 2, 1)))
    # r cos_i = (y - x).n_i and r cos_j = (x - y).n_j
    cos_i = np.einsum("bqx,bx->bq", y, ni)[:, None, :] - np.einsum("bpx,bx->bp", x, ni)[:, :, None]
    cos_j = np.einsum("bpx,bx->bp", x, nj)[:, :, None] - np.einsum("bqx,bx->bq", y, nj)[:, None, :]
    kernel = np.maximum(cos_i, 0) * np.maximum(cos_j, 0) / (math.pi * r2 * r2)
    wi = weights[i] * patches.areas[i][:, None]
    wj = weights[j] * patches.areas[j][:, None]
    return np.matmul(wi[:, None, :], np.matmul(kernel, wj[:, :, None]))[:, 0, 0]


class _Geometry:
    """Per-patch data the pairs share: corner arrays, radii, Gauss rules (built once)."""

    def __init__(self, patches):
        self.patches = weakref.ref(patches)
        self.polygons = patches.polygons()
        self.radius = np.linalg.norm(self.polygons - patches.centroids[:, None], axis=2).max(axis=1)
        self.eps = 1e-12 * float(np.ptp(patches.vertices, axis=0).max())
        self._rules = {}

    def rule(self, order):
        if order not in self._rules:
            patches = self.patches()
            self._rules[order] = sample_points(patches, np.arange(patches.n), order)
        return self._rules[order]


def _geometry(patches) -> _Geometry:
    from .base import cached_on
    return cached_on(patches, "analytic geometry", _Geometry)
