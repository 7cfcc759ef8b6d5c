"""Exact unoccluded form factors between planar polygons, in batches (numpy).

Two closed forms do the work:

* **Polygon to polygon** (Sparrow's double contour integral, by Stokes' theorem):

      A_i F_ij = 1/(2 pi)  sum over edges e of i, f of j  (e . f) int_e int_f ln r  ds dt

  valid when each polygon lies wholly in front of the other (clip first). The inner
  integral along ``f`` is elementary; the outer one is Gauss-Legendre quadrature, graded
  geometrically toward the points where the integrand is singular (edges that meet, touch,
  or pass close: shared edges and vertices make ln r blow up there), so shared edges and
  vertices are as accurate as distant pairs.
* **Differential area to polygon** (Lambert's contour formula; what the Nusselt analog
  measures):

      F_dA,j = 1/(2 pi) sum over edges k of j  gamma_k  n . (R_k x R_k+1) / |R_k x R_k+1|

  with ``R_k`` the vectors from the point to the corners and ``gamma_k`` the angle between
  consecutive ones.

Polygons come as (b, k, 3) arrays, counter-clockwise seen from the side their normal points
to; a shorter polygon repeats its last corner (zero-length edges contribute nothing).
"""
from __future__ import annotations

import math

import numpy as np

GRADING = 0.35         # ratio of successive subintervals toward a singular point
NEAR_NODES = 10        # Gauss points per graded subinterval
RELATIVE_FLOOR = 1e-14  # grading stops this close to a singular point (relative to the edge)
TARGET_DIGITS = 12     # plain Gauss rules are sized for this many digits (the terms'
                       # sum cancels: 12 give ~1e-10 relative in the total)


def clip_to_front(polygons: np.ndarray, point: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """The part of each convex polygon on the front side of a plane (Sutherland-Hodgman).

    Parameters
    ----------
    polygons : (b, k, 3) float
    point, normal : (b, 3) float
        A point of the plane and its normal; "front" is where ``normal`` points.

    Returns
    -------
    (b, k + 1, 3) float
        The clipped polygons, padded by repeating their first corner (an empty result is
        all zeros: every edge has length zero).
    """
    b, k, _ = polygons.shape
    nxt = np.roll(polygons, -1, axis=1)
    d_cur = np.einsum("bkx,bx->bk", polygons - point[:, None], normal)
    d_nxt = np.roll(d_cur, -1, axis=1)
    keep_cur = d_cur >= 0
    crosses = (d_cur >= 0) != (d_nxt >= 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(crosses, d_cur / (d_cur - d_nxt), 0.0)
    cut = polygons + t[..., None] * (nxt - polygons)
    candidates = np.stack([polygons, cut], axis=2).reshape(b, 2 * k, 3)
    valid = np.stack([keep_cur, crosses], axis=2).reshape(b, 2 * k)
    order = np.argsort(~valid, axis=1, kind="stable")
    packed = np.take_along_axis(candidates, order[..., None], axis=1)[:, :k + 1]
    count = np.minimum(valid.sum(axis=1), k + 1)
    first = packed[:, :1]
    slot = np.arange(k + 1)[None, :]
    out = np.where((slot < count[:, None])[..., None], packed, first)
    out[count == 0] = 0.0
    return out


def polygon_to_polygon(poly_i: np.ndarray, poly_j: np.ndarray,
                       digits: int = TARGET_DIGITS) -> np.ndarray:
    """A_i F_ij for pairs of polygons that lie wholly in front of each other.

    Parameters
    ----------
    poly_i, poly_j : (b, k, 3) float
    digits : int
        The Gauss rules are sized for this many digits, and the grading toward singular
        points stops 100 times closer than that (relative to the edge). The default's
        errors are about 1e-10 relative; 10 halve the cost with errors up to 1e-6
        relative (measured on room's first links: 9e-7 at worst, 2e-11 absolute).

    Returns
    -------
    (b,) float
        Area of ``poly_i`` times its form factor to ``poly_j`` (symmetric in i and j).
    """
    b = len(poly_i)
    p0, a, len_a = _edges(poly_i)
    q0, e, len_e = _edges(poly_j)
    # every edge of i against every edge of j; only pairs of non-perpendicular edges of
    # non-zero length contribute (e . f = 0 kills the rest)
    dot = np.einsum("bkx,blx->bkl", a, e)
    scale = np.maximum(len_a.max(axis=1), len_e.max(axis=1))[:, None, None]
    live = (len_a[:, :, None] > 1e-15 * scale) & (len_e[:, None, :] > 1e-15 * scale) & \
        (np.abs(dot) > 1e-15)
    pair, k, l = np.nonzero(live)
    # ln(r / D): the constant ln D integrates to zero around closed contours, and taking
    # D ~ the distance of the polygons keeps the terms (which cancel) small
    gap = poly_i.mean(axis=1) - poly_j.mean(axis=1)
    ref = np.maximum(np.sqrt(np.einsum("bx,bx->b", gap, gap)), scale[:, 0, 0])
    total = np.zeros(b)
    for chunk in np.array_split(np.arange(len(pair)), max(1, len(pair) // 200_000)):
        pc, kc, lc = pair[chunk], k[chunk], l[chunk]
        values = dot[pc, kc, lc] * _edge_pair_integrals(
            p0[pc, kc], a[pc, kc], len_a[pc, kc], q0[pc, lc], e[pc, lc], len_e[pc, lc], ref[pc],
            digits)
        total += np.bincount(pc, weights=values, minlength=b)
    return total / (2 * math.pi)


def _edges(polygons):
    start = polygons
    vec = np.roll(polygons, -1, axis=1) - polygons
    length = np.sqrt(np.einsum("bkx,bkx->bk", vec, vec))
    unit = vec / np.where(length > 0, length, 1.0)[..., None]
    return start, unit, length


def _edge_pair_integrals(P0, a, L1, Q0, b, L2, ref, digits=TARGET_DIGITS):
    """int_0^L1 int_0^L2 ln(|P0 + s a - Q0 - t b| / ref) ds dt, less the terms that cancel
    around closed contours, for (m,) edge pairs (unit directions a, b)."""
    out = np.zeros(len(P0))
    floor = RELATIVE_FLOOR * 10.0 ** (TARGET_DIGITS - digits)
    # a lower bound on the distance of the two segments: most pairs are plainly far apart,
    # and only the others need their singular points found
    mid = P0 + 0.5 * L1[:, None] * a - Q0 - 0.5 * L2[:, None] * b
    bound = np.sqrt(np.einsum("ij,ij->i", mid, mid)) - 0.5 * (L1 + L2)
    close = np.flatnonzero(bound < L1)
    distances = np.repeat(np.maximum(bound, 0)[:, None], 3, axis=1)
    candidates = np.zeros((len(P0), 3))
    candidates[close], distances[close] = _singular_points(P0[close], a[close], L1[close],
                                                           Q0[close], b[close], L2[close])
    near = distances < L1[:, None]
    levels = np.where(near, np.ceil(np.log(np.maximum(distances / L1[:, None], floor))
                                    / math.log(GRADING)), 0).astype(int)
    levels = np.maximum(levels, near.astype(int))
    graded = levels.sum(axis=1) > 0
    # plain Gauss rules, sized by how far the nearest singular point is
    plain = np.flatnonzero(~graded)
    gap = 2 * distances[plain].min(axis=1) / L1[plain]
    rho = 1 + gap + np.sqrt((1 + gap) ** 2 - 1)
    nodes = np.clip(np.ceil(digits * math.log(10) / (2 * np.log(rho))), 3, 12).astype(int)
    for m in np.unique(nodes):
        sel = plain[nodes == m]
        x, w = _gauss(m)
        s = L1[sel, None] * x[None, :]
        out[sel] = (_inner(P0[sel], a[sel], Q0[sel], b[sel], L2[sel], ref[sel], s)
                    * (L1[sel, None] * w)).sum(axis=1)
    # graded composite rules toward each singular point, bucketed by size
    near_idx = np.flatnonzero(graded)
    if len(near_idx):
        count = 2 + (2 * levels[near_idx] + 1).sum(axis=1)
        size = 2 ** np.ceil(np.log2(count)).astype(int)
        for n_break in np.unique(size):
            sel = near_idx[size == n_break]
            breaks = _breakpoints(candidates[sel], levels[sel], L1[sel], n_break)
            x, w = _gauss(NEAR_NODES)
            lo, width = breaks[:, :-1], np.diff(breaks, axis=1)
            s = (lo[..., None] + width[..., None] * x).reshape(len(sel), -1)
            weights = (width[..., None] * w).reshape(len(sel), -1)
            out[sel] = (_inner(P0[sel], a[sel], Q0[sel], b[sel], L2[sel], ref[sel], s)
                        * weights).sum(axis=1)
    return out


def _gauss(m):
    x, w = np.polynomial.legendre.leggauss(int(m))
    return (x + 1) / 2, w / 2


def _breakpoints(candidates, levels, L1, n_break):
    """(m, n_break) sorted breakpoints in [0, L1]: graded toward each candidate point."""
    m, c = candidates.shape
    kmax = int(levels.max())
    j = np.arange(kmax + 1)
    step = L1[:, None, None] * GRADING ** j[None, None, :]           # (m, 1, kmax + 1)
    use = j[None, None, :] <= levels[:, :, None]                       # (m, c, kmax + 1)
    use &= levels[:, :, None] > 0
    left = np.where(use, candidates[:, :, None] - step, L1[:, None, None])
    right = np.where(use, candidates[:, :, None] + step, L1[:, None, None])
    centre = np.where(levels > 0, candidates, L1[:, None])
    pts = np.concatenate([np.zeros((m, 1)), L1[:, None], centre,
                          left.reshape(m, -1), right.reshape(m, -1)], axis=1)
    pts = np.clip(pts, 0, L1[:, None])
    pts = np.sort(pts, axis=1)
    if pts.shape[1] < n_break:
        pts = np.concatenate([pts, np.repeat(L1[:, None], n_break - pts.shape[1], axis=1)], axis=1)
    # keep the n_break smallest distinct values is unnecessary: duplicates give empty intervals
    return pts


def _singular_points(P0, a, L1, Q0, b, L2):
    """Parameters on edge e (and distances to edge f) where the integrand may be singular:
    the closest approach of the two segments, and the points of e nearest f's two ends."""
    s_star, t_star = _closest_parameters(P0, a * L1[:, None], Q0, b * L2[:, None])
    s_star = s_star * L1
    gap = np.linalg.norm(P0 + s_star[:, None] * a - (Q0 + (t_star * L2)[:, None] * b), axis=1)
    params, dists = [s_star], [gap]
    for end in (Q0, Q0 + L2[:, None] * b):
        s = np.clip(np.einsum("ij,ij->i", end - P0, a), 0, L1)
        params.append(s)
        dists.append(np.linalg.norm(P0 + s[:, None] * a - end, axis=1))
    return np.stack(params, axis=1), np.stack(dists, axis=1)


def _closest_parameters(p1, d1, p2, d2):
    """Parameters in [0, 1] of the closest points of segments p1 + s d1 and p2 + t d2
    (Ericson, Real-Time Collision Detection, 5.1.9), vectorised."""
    r = p1 - p2
    aa = np.einsum("ij,ij->i", d1, d1)
    ee = np.einsum("ij,ij->i", d2, d2)
    f = np.einsum("ij,ij->i", d2, r)
    c = np.einsum("ij,ij->i", d1, r)
    bb = np.einsum("ij,ij->i", d1, d2)
    denom = aa * ee - bb * bb
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(denom > 1e-14 * aa * ee, np.clip((bb * f - c * ee) / denom, 0, 1), 0.0)
        t = (bb * s + f) / ee
        s = np.where(t < 0, np.clip(-c / aa, 0, 1), np.where(t > 1, np.clip((bb - c) / aa, 0, 1), s))
        t = np.clip(t, 0, 1)
    return s, t


def _inner(P0, a, Q0, b, L2, ref, s):
    """int_0^L2 ln(|w - t b| / ref) dt at w = P0 + s a - Q0, for (m, p) parameters s.

    Elementary: with x = t - w.b and h the distance of w from f's line,
    int ln r dt = [x/2 ln((x^2 + h^2) / ref^2) + h atan(x / h) - x]. Far from the line
    (h >> x) the last two terms nearly cancel, and what is left, -x^3 / (3 h^2) + ..., is
    what the form factor is made of: it is summed as a series there. Both w.b and h^2 are
    polynomials in s, so no (m, p, 3) arrays are formed.
    """
    w0 = P0 - Q0
    c = np.einsum("mx,mx->m", w0, b)[:, None] + s * np.einsum("mx,mx->m", a, b)[:, None]
    p, q = np.cross(w0, b), np.cross(a, b)        # w x b = p + s q
    pp = np.einsum("mx,mx->m", p, p)[:, None]
    pq = np.einsum("mx,mx->m", p, q)[:, None]
    qq = np.einsum("mx,mx->m", q, q)[:, None]
    h2 = np.maximum(pp + s * (2 * pq + s * qq), 0.0)
    h = np.sqrt(h2)
    r2 = ref[:, None] ** 2

    def g(x):
        return 0.5 * _xlogy(x, (x * x + h2) / r2) + _h_atan_minus_x(x, h)

    return g(L2[:, None] - c) - g(-c)


def _h_atan_minus_x(x, h):
    """h atan(x / h) - x, accurate also where |x| << h (there as a series)."""
    out = h * np.arctan2(x, h) - x
    small = np.abs(x) < 0.125 * h
    if small.any():
        hs = h[small]
        z = x[small] / hs
        z2 = z * z
        # atan z - z = z sum_k>=1 (-1)^k z^2k / (2k + 1), in Horner form; 14 terms reach
        # double precision at |z| = 1/8
        series = np.zeros_like(z)
        for k in range(14, 0, -1):
            series = z2 * ((-1) ** k / (2 * k + 1) + series)
        out[small] = hs * z * series
    return out


def _xlogy(x, y):
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(x == 0, 0.0, x * np.log(np.where(y > 0, y, 1.0)))


def point_to_polygon(points: np.ndarray, normals: np.ndarray, polygons: np.ndarray) -> np.ndarray:
    """Form factor from differential areas to polygons (Lambert's contour formula).

    Parameters
    ----------
    points, normals : (b, 3) float
        Where the differential areas are and which way they face.
    polygons : (b, k, 3) float
        Counter-clockwise seen from the side their normal points to. The part behind the
        differential area's plane is clipped off; a polygon whose back faces the point
        gives 0.

    Returns
    -------
    (b,) float
    """
    return front_point_to_polygon(points, normals, clip_to_front(polygons, points, normals))


def front_point_to_polygon(points: np.ndarray, normals: np.ndarray,
                           polygons: np.ndarray) -> np.ndarray:
    """:func:`point_to_polygon` for polygons already clipped to the front of each point's
    plane (by :func:`clip_to_front`): points of one plane share one clip, so a caller with
    many points per plane clips once per plane, not once per point.

    Parameters
    ----------
    points, normals : (b, 3) float
    polygons : (b, k, 3) float
        No part behind the point's plane.

    Returns
    -------
    (b,) float
    """
    # by components, (b, k) arrays each: np.cross on (b, k, 3) spent most of the time
    x, y, z = (polygons[..., c] - points[:, c, None] for c in range(3))
    x1, y1, z1 = (np.roll(c, -1, axis=1) for c in (x, y, z))
    cx, cy, cz = y * z1 - z * y1, z * x1 - x * z1, x * y1 - y * x1
    norm = np.sqrt(cx * cx + cy * cy + cz * cz)
    angle = np.arctan2(norm, x * x1 + y * y1 + z * z1)
    facing = cx * normals[:, 0, None] + cy * normals[:, 1, None] + cz * normals[:, 2, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        term = np.where(norm > 0, angle * facing / norm, 0.0)
    # a polygon seen from behind comes out negative: it sends nothing to the point
    return np.maximum(-term.sum(axis=1) / (2 * math.pi), 0.0)


def point_to_point(x_i, n_i, x_j, n_j):
    """The form-factor kernel between two differential areas, cos_i cos_j / (pi r^2).

    The definition itself, for teaching and as an independent check: integrate it over both
    patches (what ``analytic`` does for far pairs) and it converges to ``polygon_to_polygon``.
    """
    d = x_j - x_i
    r2 = np.einsum("...x,...x->...", d, d)
    cos_i = np.einsum("...x,...x->...", d, n_i) / np.sqrt(r2)
    cos_j = -np.einsum("...x,...x->...", d, n_j) / np.sqrt(r2)
    return np.maximum(cos_i, 0) * np.maximum(cos_j, 0) / (math.pi * r2)
