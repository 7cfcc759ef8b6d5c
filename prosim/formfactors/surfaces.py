"""The view factor between two surfaces of many patches, without the matrix.

``view_factor`` between meshes of 10^4 triangles each has 10^8 pairs: the exact contour
integral of every pair (about 12 us each here) takes 20 minutes. Most pairs are far apart
for their size, and there the kernel at the two centroids,

    A_i F_ij ~ a_i a_j cos_i cos_j / (pi r^2),

is within about (s / d)^2 of the pair's exchange (s the patches' radii, d their distance:
the one-point rule is exact for the kernel's linear part), and all such terms are summed
as arrays, a block of pairs at a time. Pairs from ``ratio`` to ``GAUSS_RATIO`` times the
sum of their radii apart add the kernel's second-order term (its Hessian against the
patches' second moments: error of order (s / d)^3, the 2 x 2 Gauss rule's accuracy at a
quarter of its work). Far pairs where one may straddle the other's plane take a 2 x 2
Gauss rule over the parts in front (cosines clamped at 0; these graze, and the rule's
error there is 3e-5 of the coaxial cylinders' factor, where they are 2 % of the pairs).
The pairs nearer than ``ratio`` times the sum of their radii are integrated exactly
(:func:`prosim.formfactors.analytic.unoccluded_exchange`: clipped to what is in front,
contour integrals). No pair is left out and none is counted twice; occlusion is ignored,
as ``analytic`` does. Accuracy (measured, ``tests/formfactors/test_surfaces.py`` and
``prosim bench viewfactors``): within 1e-4 of the closed forms for parallel and
perpendicular plates, coaxial discs and cylinders at the default ``ratio``.

With obstacles, each pair's exchange is weighted by its visibility, taken at the centroids
(one shadow ray, Embree) and found for groups of pairs first, as hierarchical radiosity
finds it for links: the patches of each surface are ordered in space (recursive bisection)
and cut into groups of ``GROUP``; between two groups, ``PROBES`` x ``PROBES`` rays join
members spread over each; where all of them pass (or all are blocked) the whole group pair
is taken as seen (or hidden), and only the group pairs where they disagree, the shadows'
edges, cast a ray per pair. An obstacle small enough to slip between every probe of a
group pair is missed there; the emitter and the receiver are taken not to hide parts of
each other (true of planar and convex ones; give a part that shadows as an obstacle too).
"""
from __future__ import annotations

import numpy as np

from ..records import Patches
from .analytic import facing, unoccluded_exchange
from .base import worker_count
from .geometry import patch_geometry
from .sampling import sample_points
from .visibility import Visibility

RATIO = 4.0           # pairs nearer than this times their radii' sum are integrated exactly
GAUSS_RATIO = 16.0    # to this: the centroid kernel and its 2nd-order term; beyond: alone
GAUSS_ORDER = 2       # of the Gauss rule for far pairs that may cross each other's plane
BLOCK = 2_000_000     # pairs per block of the kernel sum (bounds the (rows, m, 3) arrays)
EXACT_BATCH = 200_000  # pairs per call of the exact integral
GAUSS_BATCH = 50_000   # pairs per batch of the Gauss rule (bounds the (k, 4, 4, 3) arrays)
GROUP = 64            # patches per group whose visibility is probed together
PROBES = 16           # members of each group that the probe rays join
SEED = 1              # of the random ray ends at shadows' edges: the same figures every run


def surface_exchange(patches: Patches, emit, receive, ratio: float = RATIO,
                     obstacles: Patches | None = None) -> tuple:
    """Sum of A_i F_ij over i in ``emit``, j in ``receive`` (two disjoint sets of patches
    of ``patches``), and how many pairs were integrated exactly.

    Parameters
    ----------
    patches : Patches
    emit, receive : (n,) int, (m,) int
    ratio : float
        Pairs whose centroids are nearer than ``ratio`` times the sum of their radii are
        integrated exactly.
    obstacles : Patches, optional
        What may block the view between the two sets (see the module's text).

    Returns
    -------
    float, int
    """
    from concurrent.futures import ThreadPoolExecutor   # numpy releases the GIL

    emit, receive = np.asarray(emit), np.asarray(receive)
    seen = None
    if obstacles is not None:
        emit = emit[spatial_order(patches.centroids[emit])]
        receive = receive[spatial_order(patches.centroids[receive])]
        seen = Seen(patches, receive, Visibility(obstacles))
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
        weight = None if seen is None else seen.block(i)       # (b, m): 1 seen, 0 hidden

        def seen_share(row, col):
            return 1.0 if weight is None else weight[row, col]

        if weight is not None:
            kernel = kernel * weight
        total = float((area[i][:, None] * a_r[None, :] * kernel).sum()) / np.pi
        row, col = np.nonzero(middle)                 # the centroids, corrected to 2nd order
        total += (_moment_exchange(centre, normal, area, moment, i[row], receive[col])
                  * seen_share(row, col)).sum()
        # far, but one may cross the other's plane: the Gauss rule over the parts in front
        # (cosines clamped at 0; a no-op for the pairs wholly in front after all)
        row, col = np.nonzero(distant & maybe)
        row, col = (x[facing(patches, i[row], receive[col])[0]] for x in (row, col))
        total += (_gauss_exchange(points, weights, normal, area, i[row], receive[col],
                                  clamp=True) * seen_share(row, col)).sum()
        row, col = np.nonzero(~distant & (clear | maybe))
        for start in range(0, len(row), EXACT_BATCH):   # near: exactly
            r, c = row[start:start + EXACT_BATCH], col[start:start + EXACT_BATCH]
            values, _ = unoccluded_exchange(patches, i[r], receive[c])
            total += float((values * seen_share(r, c)).sum())
        return total, len(row)

    points, weights = sample_points(patches, np.arange(patches.n), GAUSS_ORDER)
    moment = second_moments(patches)
    rows = max(1, BLOCK // max(1, len(receive)))
    rows = rows if seen is None else max(1, rows // GROUP) * GROUP   # whole groups a block
    blocks = [emit[lo:lo + rows] for lo in range(0, len(emit), rows)]
    with ThreadPoolExecutor(worker_count()) as pool:
        done = list(pool.map(block, blocks))
    return sum(t for t, _ in done), sum(k for _, k in done)


def _gauss_exchange(points, weights, normal, area, i, j, clamp=False) -> np.ndarray:
    """(k,) A_i F_ij of the pairs (i[k], j[k]) by the product Gauss rule (points (n, q, 3),
    weights (n, q) summing to 1), for pairs wholly in front of each other."""
    out = np.zeros(len(i))
    for lo in range(0, len(i), GAUSS_BATCH):
        a, b = i[lo:lo + GAUSS_BATCH], j[lo:lo + GAUSS_BATCH]
        d = points[b][:, None, :, :] - points[a][:, :, None, :]              # (k, q, q, 3)
        h_i = np.einsum("kpqx,kx->kpq", d, normal[a])
        h_j = -np.einsum("kpqx,kx->kpq", d, normal[b])
        r2 = np.einsum("kpqx,kpqx->kpq", d, d)
        if clamp:
            h_i, h_j = np.maximum(h_i, 0), np.maximum(h_j, 0)
        w = weights[a][:, :, None] * weights[b][:, None, :]
        out[lo:lo + GAUSS_BATCH] = area[a] * area[b] * np.einsum(
            "kpq,kpq->k", w, h_i * h_j / r2 ** 2) / np.pi
    return out


def second_moments(patches: Patches) -> np.ndarray:
    """(n, 3, 3): each patch's second moment about its centroid per unit area,
    (1/A) int (x - c)(x - c)^T dA (a 3 x 3 Gauss rule: exact for the bilinear map)."""
    points, weights = sample_points(patches, np.arange(patches.n), 3)
    offset = points - patches.centroids[:, None, :]
    return np.einsum("nq,nqx,nqy->nxy", weights, offset, offset)


def _moment_exchange(centre, normal, area, moment, i, j) -> np.ndarray:
    """(k,) A_i F_ij of the pairs (i[k], j[k]) by the kernel at the centroids plus its
    second-order term: with d = c_j - c_i, a = n_i, b = -n_j and K(d) = (a.d)(b.d) / (pi
    |d|^4), the mean of K over both patches is K + tr((M_i + M_j) H) / 2 + O(s^3 / d^3),
    H the Hessian of K in d and M the patches' second moments. About four kernel
    evaluations' work a pair, where a 2 x 2 Gauss rule on each patch takes sixteen."""
    out = np.zeros(len(i))
    for lo in range(0, len(i), GAUSS_BATCH):
        p, q = i[lo:lo + GAUSS_BATCH], j[lo:lo + GAUSS_BATCH]
        d = centre[q] - centre[p]
        a, b = normal[p], -normal[q]
        m = moment[p] + moment[q]                                          # (k, 3, 3)
        ad, bd = np.einsum("kx,kx->k", a, d), np.einsum("kx,kx->k", b, d)
        r2 = np.einsum("kx,kx->k", d, d)
        md = np.einsum("kxy,ky->kx", m, d)
        dmd, amd, bmd = (np.einsum("kx,kx->k", md, v) for v in (d, a, b))
        amb = np.einsum("kx,kxy,ky->k", a, m, b)
        trace = np.einsum("kxx->k", m)
        product = ad * bd
        second = (product * (24 * dmd / r2 - 4 * trace) - 8 * (bd * amd + ad * bmd)) / r2 ** 3 \
            + 2 * amb / r2 ** 2
        out[lo:lo + GAUSS_BATCH] = area[p] * area[q] * (product / r2 ** 2 + second / 2) / np.pi
    return out


def spatial_order(points: np.ndarray, leaf: int = GROUP) -> np.ndarray:
    """(n,) int: an order of the points (n, 3) in which every run of ``leaf`` (from the
    start) lies close together: recursive halving at the median of the longest side."""
    order = np.arange(len(points))
    pieces, out = [order], []
    while pieces:
        piece = pieces.pop()
        if len(piece) <= leaf:
            out.append(piece)
            continue
        axis = np.ptp(points[piece], axis=0).argmax()
        # split at a multiple of leaf, so that runs of leaf do not straddle two halves
        half = (len(piece) // 2 + leaf - 1) // leaf * leaf
        ranked = piece[np.argsort(points[piece, axis], kind="stable")]
        pieces += [ranked[half:], ranked[:half]]
    return np.concatenate(out)


class Seen:
    """Which pairs of patches see each other past the obstacles, a block of emitters at a
    time (see the module's text: probe rays between groups, a ray per pair where the
    probes disagree).

    Parameters
    ----------
    patches : Patches
    receive : (m,) int
        The receivers, in :func:`spatial_order` (runs of ``GROUP`` are the groups).
    visibility : Visibility
        Shadow rays against the obstacles.
    """

    def __init__(self, patches: Patches, receive, visibility: Visibility):
        self.receive, self.visibility = receive, visibility
        self.lift = visibility.offset * patches.normals     # rays start just off a patch
        self.centres = patches.centroids + self.lift           # the probes' ends
        self.points = UniformPoints(patches.polygons())
        self.rays = 0

    def _clear(self, a, b) -> np.ndarray:
        self.rays += len(a)
        return self.visibility.unblocked(self.centres[a], self.centres[b])

    def block(self, emit) -> np.ndarray:
        """(b, m) float: 1 where emitter ``emit[k]`` and receiver ``m`` see each other, 0
        where they do not; ``emit`` is a run of whole groups in spatial order."""
        out = np.ones((len(emit), len(self.receive)))
        starts_e = range(0, len(emit), GROUP)
        starts_r = range(0, len(self.receive), GROUP)
        probe_e = [emit[lo:lo + GROUP][_spread(len(emit[lo:lo + GROUP]))] for lo in starts_e]
        probe_r = [self.receive[lo:lo + GROUP][_spread(len(self.receive[lo:lo + GROUP]))]
                   for lo in starts_r]
        pairs = [(ge, gr) for ge in range(len(starts_e)) for gr in range(len(starts_r))]
        a = np.concatenate([np.repeat(probe_e[ge], len(probe_r[gr])) for ge, gr in pairs])
        b = np.concatenate([np.tile(probe_r[gr], len(probe_e[ge])) for ge, gr in pairs])
        clear = self._clear(a, b)
        counts = np.array([len(probe_e[ge]) * len(probe_r[gr]) for ge, gr in pairs])
        passed = np.add.reduceat(clear, np.r_[0, np.cumsum(counts)[:-1]])
        for (ge, gr), k, n in zip(pairs, passed, counts):
            rows = slice(starts_e[ge], starts_e[ge] + GROUP)
            cols = slice(starts_r[gr], starts_r[gr] + GROUP)
            if k == 0:
                out[rows, cols] = 0.0
            elif k < n:                     # a shadow's edge: the share of each pair seen
                out[rows, cols] = self.shares(emit[rows], self.receive[cols])
        return out

    def shares(self, e, r) -> np.ndarray:
        """(len(e), len(r)) float, 0 or 1: whether a ray between a random point of each
        patch of the pair passes, an unbiased estimate of the pair's visibility. Fixed
        points (centroids, Gauss points) would err the same way all along a shadow's edge
        where it runs along a regular mesh's rows, and those errors add up (to 4e-4 between
        plates of 10^4 triangles, measured); random ones cancel."""
        a = np.repeat(e, len(r))
        b = np.tile(r, len(e))
        # a stream of its own for each group pair: the same points whatever the threads' order
        random = np.random.default_rng((SEED, int(e[0]), int(r[0])))
        p, q = self.points(a, random) + self.lift[a], self.points(b, random) + self.lift[b]
        self.rays += len(a)
        return self.visibility.unblocked(p, q).reshape(len(e), len(r)).astype(float)


class UniformPoints:
    """Points uniformly distributed over patches: a triangle, or a quad as its triangles
    0-1-2 and 0-2-3 (one chosen by area), then a point of it by folded barycentrics.

    Parameters
    ----------
    polygons : (n, 4, 3) float
        As :meth:`Patches.polygons` gives them (a triangle repeats its third corner).
    """

    def __init__(self, polygons: np.ndarray):
        o, p1, p2, p3 = (polygons[:, k] for k in range(4))
        a1 = np.linalg.norm(np.cross(p1 - o, p2 - o), axis=1)
        a2 = np.linalg.norm(np.cross(p2 - o, p3 - o), axis=1)
        self.first = a1 / (a1 + a2)
        self.o, self.edges = o, np.stack([p1 - o, p2 - o, p2 - o, p3 - o], axis=1)

    def __call__(self, index: np.ndarray, random: np.random.Generator) -> np.ndarray:
        """(k, 3): a point on each patch of ``index`` (k,)."""
        u, v, w = random.random((3, len(index)))
        second = 2 * (w >= self.first[index])          # which triangle: edges 0-1 or 2-3
        flip = u + v > 1                                  # fold the square onto the triangle
        u, v = np.where(flip, 1 - u, u), np.where(flip, 1 - v, v)
        edges = self.edges[index[:, None], second[:, None] + np.arange(2)]    # (k, 2, 3)
        return self.o[index] + u[:, None] * edges[:, 0] + v[:, None] * edges[:, 1]


def _spread(n: int) -> np.ndarray:
    """Up to PROBES positions spread over a run of n (spatially ordered) patches."""
    return np.unique(np.linspace(0, n - 1, min(n, PROBES)).round().astype(int))
