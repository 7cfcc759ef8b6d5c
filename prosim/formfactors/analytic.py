"""``analytic``: exact unoccluded form factors between planar polygons.

Every pair of patches is clipped to the part of each in front of the other, then integrated
in closed form: the double contour integral (Sparrow 1963; the polygon-to-polygon form of
Schroeder & Hanrahan 1993) with the inner integral elementary and the outer one graded
Gauss-Legendre quadrature, accurate also for patches that share an edge or a vertex. Pairs
much farther apart than they are large are integrated as the kernel itself (Gauss on both
patches), where the contour terms would cancel to a few digits. See
:mod:`prosim.formfactors.polygons`.

It ignores occlusion: in a scene where something stands between two patches it gives what
they would exchange without it (row sums then exceed 1). It is the reference the other
methods are judged against.

Parameters
----------
far_ratio : float, default 50
    Pairs whose centres are farther apart than ``far_ratio`` times their larger diameter
    use kernel quadrature (order 3: error ~ (1 / far_ratio)^6 relative).

Accuracy (declared; tested against Howell's closed forms): 1e-9 relative on ordinary
configurations, 1e-6 at the extremes (plates 1e-3 and 1e3 widths apart, 1000:1 strips,
shared edges, nearly coplanar). Reciprocity A_i F_ij = A_j F_ji holds to rounding: each pair
is computed once.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .base import FormFactorError, PairwiseMethod
from .polygons import clip_to_front, kernel_quadrature, polygon_to_polygon

@dataclass(frozen=True)
class Analytic(PairwiseMethod):
    far_ratio: float = 50.0

    name: ClassVar[str] = "analytic"
    exact_unoccluded: ClassVar[bool] = True

    def __post_init__(self):
        if not self.far_ratio >= 10:
            raise FormFactorError(f"analytic: far_ratio is {self.far_ratio}; use 10 or more "
                                  "(closer pairs need the contour integral)")

    def _exchange(self, patches, i, j, back=False):
        values, seen = unoccluded_exchange(patches, i, j, self.far_ratio, back=back)
        return values, {"pairs": seen}


def unoccluded_exchange(patches, i, j, far_ratio=50.0, back=False):
    """A_i F_ij for pairs of distinct patches, ignoring occlusion, and how many pairs see
    each other.

    Parameters
    ----------
    patches : Patches
    i, j : (b,) int
    far_ratio : float
        Pairs farther apart than this times their larger diameter use kernel quadrature.
    back : bool
        From the back of patch i (its normal turned round): what a transmitting patch
        sends through itself.

    Returns
    -------
    (b,) float, int
    """
    poly = patches.polygons()
    normals, centroids = patches.normals, patches.centroids
    pi, pj = poly[i], poly[j]
    ni = normals[i]
    if back:
        pi, ni = pi[:, ::-1], -ni
    size = float(np.ptp(patches.vertices, axis=0).max())
    eps = 1e-12 * size
    # signed heights of each polygon's corners over the other's plane
    hj = np.einsum("bkx,bx->bk", pj - centroids[i][:, None], ni)
    hi = np.einsum("bkx,bx->bk", pi - centroids[j][:, None], normals[j])
    sees = (hj.max(axis=1) > eps) & (hi.max(axis=1) > eps)
    out = np.zeros(len(i))
    if not sees.any():
        return out, 0
    idx = np.flatnonzero(sees)
    whole = (hj[idx].min(axis=1) >= -eps) & (hi[idx].min(axis=1) >= -eps)
    radius = np.maximum(np.linalg.norm(pi[idx] - centroids[i[idx]][:, None], axis=2).max(axis=1),
                        np.linalg.norm(pj[idx] - centroids[j[idx]][:, None], axis=2).max(axis=1))
    gap = np.linalg.norm(centroids[i[idx]] - centroids[j[idx]], axis=1)
    far = whole & (gap > 2 * far_ratio * radius)
    if far.any():
        f = idx[far]
        out[f] = kernel_quadrature(pi[f], pj[f], order=3)
    near = idx[~far & whole]
    if len(near):
        out[near] = polygon_to_polygon(pi[near], pj[near])
    cut = idx[~whole]  # one straddles the other's plane: keep the parts in front
    if len(cut):
        a = clip_to_front(pi[cut], centroids[j[cut]], normals[j[cut]])
        b = clip_to_front(pj[cut], centroids[i[cut]], ni[cut])
        out[cut] = polygon_to_polygon(a, b)
    return np.maximum(out, 0.0), int(sees.sum())
