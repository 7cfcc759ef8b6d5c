"""The view factor between two surfaces of many patches, without the matrix.

``view_factor`` between meshes of 10^4 triangles each has 10^8 pairs: the exact contour
integral of every pair (about 12 us each here) takes 20 minutes. Most pairs are far apart
for their size, and there the kernel at the two centroids,

    A_i F_ij ~ a_i a_j cos_i cos_j / (pi r^2),

is within about (s / d)^2 of the pair's exchange (s the patches' radii, d their distance:
the one-point rule is exact for the kernel's linear part), and all such terms are summed
as arrays, a block of pairs at a time. Pairs from ``ratio`` to ``GAUSS_RATIO`` times the
sum of their radii apart take a 2 x 2 Gauss rule on each patch instead (error of a higher
order in s / d). The pairs nearer than ``ratio`` times the sum of their radii, or where one
may straddle the other's plane, are integrated exactly
(:func:`prosim.formfactors.analytic.unoccluded_exchange`: clipped to what is in front,
contour integrals). No pair is left out and none is counted twice; occlusion is ignored,
as ``analytic`` does. Accuracy (measured, ``tests/formfactors/test_surfaces.py`` and
``prosim bench viewfactors``): within 1e-4 of the closed forms for parallel and
perpendicular plates and coaxial discs at the default ``ratio``.
"""
from __future__ import annotations

import numpy as np

from ..records import Patches
from .analytic import facing, unoccluded_exchange
from .base import worker_count
from .geometry import patch_geometry
from .sampling import sample_points

RATIO = 4.0           # pairs nearer than this times their radii' sum are integrated exactly
GAUSS_RATIO = 16.0    # from there to this, by a 2 x 2 Gauss rule on each patch; beyond, by
GAUSS_ORDER = 2       # the kernel at the centroids
BLOCK = 2_000_000     # pairs per block of the kernel sum (bounds the (rows, m, 3) arrays)
EXACT_BATCH = 200_000  # pairs per call of the exact integral
GAUSS_BATCH = 50_000   # pairs per batch of the Gauss rule (bounds the (k, 4, 4, 3) arrays)


def surface_exchange(patches: Patches, emit, receive, ratio: float = RATIO) -> tuple:
    """Sum of A_i F_ij over i in ``emit``, j in ``receive`` (two disjoint sets of patches
    of ``patches``), and how many pairs were integrated exactly.

    Parameters
    ----------
    patches : Patches
    emit, receive : (n,) int, (m,) int
    ratio : float
        Pairs whose centroids are nearer than ``ratio`` times the sum of their radii are
        integrated exactly.

    Returns
    -------
    float, int
    """
    from concurrent.futures import ThreadPoolExecutor   # numpy releases the GIL

    emit, receive = np.asarray(emit), np.asarray(receive)
    geo = patch_geometry(patches)
    centre, normal, area = patches.centroids, patches.normals, patches.areas
    radius = np.linalg.norm(geo.polygons - centre[:, None, :], axis=2).max(axis=1)
    c_r, n_r, a_r, s_r = centre[receive], normal[receive], area[receive], radius[receive]

    def block(i):
        d = c_r[None, :, :] - centre[i][:, None, :]                       # (b, m, 3)
        h_i = np.einsum("bmx,bx->bm", d, normal[i])                       # r cos_i
        h_j = -np.einsum("bmx,mx->bm", d, n_r)                            # r cos_j
        r2 = np.einsum("bmx,bmx->bm", d, d)
        reach = radius[i][:, None] + s_r[None, :]
        distant = r2 > (ratio * reach) ** 2
        # wholly in front of each other by the centroids (each one's height over the other's
        # plane beyond the other's radius); the others that may see each other are checked
        # corner by corner
        clear = (h_i > s_r[None, :]) & (h_j > radius[i][:, None])
        maybe = ~clear & (h_i > -s_r[None, :]) & (h_j > -radius[i][:, None])
        far = distant & clear
        middle = far & (r2 < (GAUSS_RATIO * reach) ** 2)
        centroids = far & ~middle
        kernel = np.where(centroids, h_i * h_j / np.where(centroids, r2, 1.0) ** 2, 0.0)
        total = float((area[i][:, None] * a_r[None, :] * kernel).sum()) / np.pi
        row, col = np.nonzero(middle)                 # a 2 x 2 Gauss rule on each patch
        total += _gauss_exchange(points, weights, normal, area, i[row], receive[col])
        row, col = np.nonzero(distant & maybe)        # far, but one may cross the other's plane
        a, b = i[row], receive[col]
        sees, whole = facing(patches, a, b)
        total += _gauss_exchange(points, weights, normal, area, a[whole], b[whole])
        row, col = np.nonzero(~distant & (clear | maybe))
        a, b = np.r_[a[sees & ~whole], i[row]], np.r_[b[sees & ~whole], receive[col]]
        for start in range(0, len(a), EXACT_BATCH):   # near, or crossing: exactly
            values, _ = unoccluded_exchange(patches, a[start:start + EXACT_BATCH],
                                            b[start:start + EXACT_BATCH])
            total += float(values.sum())
        return total, len(a)

    points, weights = sample_points(patches, np.arange(patches.n), GAUSS_ORDER)
    rows = max(1, BLOCK // max(1, len(receive)))
    blocks = [emit[lo:lo + rows] for lo in range(0, len(emit), rows)]
    with ThreadPoolExecutor(worker_count()) as pool:
        done = list(pool.map(block, blocks))
    return sum(t for t, _ in done), sum(k for _, k in done)


def _gauss_exchange(points, weights, normal, area, i, j) -> float:
    """Sum over the pairs (i[k], j[k]) of A_i F_ij by the product Gauss rule (points (n,
    q, 3), weights (n, q) summing to 1), for pairs wholly in front of each other."""
    total = 0.0
    for lo in range(0, len(i), GAUSS_BATCH):
        a, b = i[lo:lo + GAUSS_BATCH], j[lo:lo + GAUSS_BATCH]
        d = points[b][:, None, :, :] - points[a][:, :, None, :]              # (k, q, q, 3)
        h_i = np.einsum("kpqx,kx->kpq", d, normal[a])
        h_j = -np.einsum("kpqx,kx->kpq", d, normal[b])
        r2 = np.einsum("kpqx,kpqx->kpq", d, d)
        w = weights[a][:, :, None] * weights[b][:, None, :]
        total += float((area[a] * area[b] * np.einsum("kpq,kpq->k", w, h_i * h_j / r2 ** 2))
                       .sum()) / np.pi
    return total
