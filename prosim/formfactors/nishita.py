"""``nishita``: exact shadows of convex occluders (Nishita & Nakamae 1985) on analytic factors.

For a pair of patches i, j the unoccluded factor comes from ``analytic``; what a convex solid
P standing between them hides is subtracted:

    A_i F_ij = A_i F_ij(unoccluded) - A_i sum_x w_x L_x(j ∩ cone_x(P))

over Gauss points x of patch i (weights w_x), where cone_x(P) is the cone from x through P
and L_x is Lambert's point-to-polygon factor. The cone is bounded by the planes through x
and P's silhouette edges (between a face that faces x and one that does not), and L_x is a
sum over the boundary of j ∩ cone: the parts of j's edges inside the cone and the parts of
the silhouette inside the pyramid from x through j. So the shadow of P on j is exact at
every x; the only approximation is the outer quadrature over patch i. Its error does not
pile up in row sums: at each x what the patches lose is what P's faces gain, so with
``side="row"`` a row sums to 1 up to the quadrature error of x -> L_x(P), a smooth function.

Pairs P hides wholly (every corner of j inside the cone from every corner of i) are 0;
pairs it cannot touch (separating axes, :func:`~prosim.formfactors.occluders.may_block`)
keep the analytic factor. Where two solids stand in a pair's way their shadows are joined
by inclusion-exclusion: L(j ∩ (C1 ∪ C2)) = L(j ∩ C1) + L(j ∩ C2) - L(j ∩ C1 ∩ C2), the last
a convex region traced the same way. A solid resting on a patch's plane is exact too: where
a boundary of j lies in a cone plane it is counted once (ties to 1e-12 of the scene's size).
Where a solid reaches behind either patch's plane, three or more solids stand in one pair's
way, a surface is not a convex solid, or for the back of a transmitting patch, the pair
falls back to ``raycast``'s visibility estimate; ``cost`` counts those pairs.

Which surfaces are convex solids, enclosures or neither: :mod:`prosim.formfactors.occluders`.

Parameters
----------
order : int, default 3 (2 with PROSIM_QUICK=1)
    order x order Gauss points on the patch the shadows are integrated over.
side : {"auto", "row", "lower", "higher"}, default "auto"
    Which patch of each pair the shadows are integrated over. "auto": the one farther from
    the solid for its size, where the shadow moves smoothly with the point (exactly
    reciprocal). "row": each row's own patch, so rows sum to 1 to the quadrature of a
    smooth function (reciprocity then holds to the quadrature error), except that a patch
    touching the solid (closer than ``NEAR`` of its size, a floor beside a box, a ceiling
    beside a lamp) takes the far patch's value. "lower", "higher": by index (exactly
    reciprocal; the same exact shadows with the quadrature's kinks in other places, so the
    two agreeing checks the quadrature).
tol : float, default 1e-12
    ``analytic``'s tolerance for the unoccluded factors.
fallback_samples : int, default 16
    Ray pairs per patch pair where the shadows cannot be done exactly.

Accuracy (declared): exact (as ``analytic``) for pairs nothing blocks; for pairs a convex
solid blocks, the error of the Gauss rule over a function with kinks (where a shadow edge
crosses a corner of j): ~1e-4 absolute per entry at order 2, ~4e-5 at order 3 on the cube
around a cube (n = 16). With ``side="row"`` rows sum to 1 within 1e-5 (order 2) in closed
scenes whose occluders are convex (1e-3 beside a thin solid set into a wall); otherwise
reciprocity is exact.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from ..bounds import Knob
from ..quick import quick
from .analytic import TOL, facing, unoccluded_exchange
from .base import Declared, PairwiseMethod
from .geometry import patch_geometry
from .occluders import Occluders, may_block
from .raycast import RayCast
from .sampling import sample_points


SIDES = ("auto", "row", "lower", "higher")
NEAR = 0.1   # patches this close to a solid (in their sizes) integrate its shadows badly: see _exchange


@dataclass(frozen=True)
class Nishita(PairwiseMethod):
    order: int = field(default_factory=lambda: 2 if quick() else 3)
    side: str = "auto"
    tol: float = 1e-12
    fallback_samples: int = 16

    name: ClassVar[str] = "nishita"
    handles_occlusion: ClassVar[bool] = True
    # the shadowed pairs are a small part of each batch, and the silhouettes are shared by
    # a batch's pairs: batches of 40 000 take a quarter less time than of 20 000 (case (d))
    pairs_per_batch: ClassVar[int] = 40_000
    compare_settings: ClassVar[tuple[dict, ...]] = ({"order": 2}, {"order": 3})
    compare_quick_settings: ClassVar[tuple[dict, ...]] = ({"order": 2},)
    bench_settings: ClassVar[tuple[dict, ...]] = (
        {"order": 2}, {"order": 3}, {"order": 2, "side": "row", "tol": 1e-7},
        {"order": 3, "side": "row"})
    cost_family: ClassVar[str] = "analytic"        # integrates every pair
    declared: ClassVar[Declared] = Declared(
        accurate_knobs={},                         # nothing blocks: the analytic factors
        accurate_error=1e-12, row_sum_error=1e-12,
        back_error=0.05)        # backs a solid may block fall back to raycast
    knobs: ClassVar[dict[str, Knob]] = {
        "order": Knob(1, 16, integer=True, why="Gauss points along a side of each patch"),
        "side": Knob(choices=SIDES), "tol": TOL,
        "fallback_samples": Knob(1, 4096, integer=True, why="raycast's samples for the pairs "
                                 "it cannot clip; above 4096 the sampling error is far below the "
                                 "mesh's")}
    # measured: room, 2725 patches, order 3, on the benches' 2-core machine
    work_rates: ClassVar[dict[str, float]] = {"pairs": 1.3e4}

    @property
    def exact_unoccluded(self) -> bool:
        """Pairs nothing blocks keep the analytic factors."""
        return True

    def _exchange(self, patches, i, j, back=False):
        own = self.side == "row" and not back
        values = np.zeros((2 if own else 1, len(i)))
        sees, whole = facing(patches, i, j, back)
        live = np.flatnonzero(sees)
        li, lj = i[live], j[live]
        occluders = Occluders.of(patches)
        # which convex solids and other surfaces may stand in each pair's way
        solid_of = occluders.solid_of
        candidates = [(solid_of[li] != k) & (solid_of[lj] != k) & may_block(s.corners, patches, li, lj)
                      for k, s in enumerate(occluders.convex)]
        others = np.zeros(len(live), bool)
        for corners in occluders.other:
            others |= may_block(corners, patches, li, lj)
        convex_count = np.sum(candidates, axis=0) if candidates else np.zeros(len(live), int)
        fallback = others | (convex_count > 2) | (back & (convex_count > 0))
        scale = patch_geometry(patches).scale
        hidden = np.zeros(len(live), bool)
        for solid, hit in zip(occluders.convex, candidates):
            sel = np.flatnonzero(hit & ~fallback)
            # the solid must lie wholly in front of both planes, so that its shadow on either
            # patch is that of the whole solid
            low = np.minimum(_lowest(solid.corners, patches, li[sel]),
                             _lowest(solid.corners, patches, lj[sel]))
            fallback[sel[low < -1e-9 * scale]] = True
            sel = sel[low >= -1e-9 * scale]
            hidden[sel[_wholly_hidden(solid, patches, li[sel], lj[sel], 1e-12 * scale)]] = True
        # hidden pairs exchange nothing; the rest start from what they would unoccluded
        open_ = ~hidden & ~fallback
        at = np.flatnonzero(open_)
        values[:, live[at]] = unoccluded_exchange(patches, li[at], lj[at], self.tol, back,
                                                  whole=whole[live[at]])[0]
        # less each solid's shadow, plus where two shadows overlap (inclusion-exclusion)
        shadowed = 0
        for k, solid in enumerate(occluders.convex):
            sel = np.flatnonzero(candidates[k] & open_)
            shadowed += len(sel)
            values[:, live[sel]] -= self._shadows(patches, solid, li[sel], lj[sel], own)
        two = np.flatnonzero((convex_count == 2) & open_)
        if len(two):
            which = np.stack(candidates)[:, two]                        # (solids, t)
            first, second = which.argmax(axis=0), len(which) - 1 - which[::-1].argmax(axis=0)
            for k, m in set(zip(first.tolist(), second.tolist())):
                both = two[(first == k) & (second == m)]
                pair = (occluders.convex[k], occluders.convex[m])
                values[:, live[both]] += self._shadows(patches, pair, li[both], lj[both], own)
        fall = np.flatnonzero(fallback)
        counts = {"pairs": len(live), "hidden pairs": int(hidden.sum()), "shadowed pairs": shadowed,
                  "fallback pairs": len(fall), "rays": 0}
        if len(fall):
            raycast = RayCast(samples=self.fallback_samples, seed=0)
            values[:, live[fall]], c = raycast.exchange(patches, li[fall], lj[fall], back=back)
            counts["rays"] = c["rays"]
        values = np.maximum(values, 0.0)
        return (values if own else values[0]), counts

    def _shadows(self, patches, solid, a, b, own):
        """What the solid (or a tuple of solids, all at once) hides of each pair (a, b),
        integrated over the patch ``side`` says: (1, m) exchanges, or (2, m) for rows a and
        b apart where ``own``."""
        if not len(a):
            return np.zeros((2 if own else 1, 0))
        if self.side in ("lower", "higher"):
            first = np.full(len(a), self.side == "lower")
        else:
            # over the patch farther from the solid for its size, where the shadow moves
            # smoothly with the point; "row" keeps each row's own patch unless that one is
            # near the solid
            ca, cb = _clearance(patches, solid, a), _clearance(patches, solid, b)
            first = ca >= cb
        over_a, over_b = np.zeros(len(a)), np.zeros(len(a))
        lower, higher = np.flatnonzero(first | own), np.flatnonzero(~first | own)
        over_a[lower] = _blocked(patches, solid, a[lower], b[lower], self.order)
        over_b[higher] = _blocked(patches, solid, b[higher], a[higher], self.order)
        if own:
            return np.stack([np.where((ca < NEAR) & (cb > ca), over_b, over_a),
                             np.where((cb < NEAR) & (ca > cb), over_a, over_b)])
        return np.where(first, over_a, over_b)[None]


def _clearance(patches, solid, index):
    """(m,) how far each patch is from the solid (the nearest of a tuple), in patch sizes (a
    lower bound: the largest height of its centroid over the solid's face planes, less its
    radius; 0 touching)."""
    if isinstance(solid, tuple):
        return np.min([_clearance(patches, s, index) for s in solid], axis=0)
    geo = patch_geometry(patches)
    height = (patches.centroids[index] @ solid.normals.T - solid.offsets).max(axis=1)
    return np.maximum(height - geo.radius[index], 0.0) / (2 * geo.radius[index])


def _lowest(corners, patches, index):
    """(m,) the lowest of the corners (c, 3) over each patch's plane."""
    return (corners @ patches.normals[index].T).min(axis=0) - patch_geometry(patches).offsets[index]


def _inside(d0, d1):
    """Where segments lie inside convex regions: the parameter interval [lo, hi] of
    p(t) = p0 + t (p1 - p0) with every signed distance (d0 at p0, d1 at p1; first axis one
    per bounding plane, (c, t)) <= 0. Returns lo, hi (t,), hi <= lo where nothing is
    inside; a plane of zero normal (d0 = d1 = 0) bounds nothing."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(d0 != d1, d0 / (d0 - d1), 0.0)
    lo = np.where((d0 > 0) & (d1 <= 0), t, 0.0).max(axis=0)
    hi = np.where((d1 > 0) & (d0 <= 0), t, 1.0).min(axis=0)
    return lo, np.where(((d0 > 0) & (d1 > 0)).any(axis=0), lo, hi)


def _wholly_hidden(solid, patches, i, j, tie):
    """(b,) bool: the solid hides all of j from all of i. For a convex solid it is enough
    that every corner of j lies in the (closed) cone from every corner of i through the
    solid, the solid standing between them: the points of j hidden from a point form a
    convex set, and so do the points of i hidden from a point. (Where corners lie on the
    cone's boundary, lines of sight only graze the solid on a set of measure zero.)"""
    if not len(i):
        return np.zeros(0, bool)
    corners = patches.corners[i]
    corners = np.where(corners >= 0, corners, corners[:, 2:3])           # (b, 4)
    apexes, at = np.unique(corners.ravel(), return_inverse=True)
    x = patches.vertices[apexes].T
    planes, _ = _silhouette(solid, x, tie)                             # (3, e, v)
    # planes . (y - x) <= tie on every used plane; an unused one (zero) always passes
    offsets = np.where(_dot3(planes, planes) > 0, -tie - _dot3(planes, x[:, None]), -1.0)
    # as (pair, corner of i x plane, 3) for one batched matrix product with j's corners
    planes = np.concatenate([planes, offsets[None]]).transpose(2, 1, 0)[at]  # (b * 4, e, 4)
    planes = planes.reshape(len(i), -1, 4)
    y = patch_geometry(patches).polygons[j]
    y = np.concatenate([y, np.ones_like(y[..., :1])], axis=2)          # (b, 4, 4)
    return np.matmul(planes, y.transpose(0, 2, 1)).max(axis=(1, 2)) <= 0


def _blocked(patches, solid, a, b, order):
    """A_a times what ``solid`` hides of patch b from patch a, (m,), by Gauss points on a;
    for a tuple of solids, what all of them hide at once (b cut by every cone: the term
    inclusion-exclusion takes off where two shadows overlap).

    At each point x the shadow is b cut by the cone from x through the solid, and Lambert's
    formula for it is a sum over its boundary: the parts of b's edges inside the cone and
    the parts of the cone's edges (the solid's silhouette) inside the pyramid from x through
    b (and inside the other cones). Each term depends only on the directions from x, so
    nothing is projected or clipped as a polygon; only the segments that cross a plane need
    their ends found. Arrays run (coordinate, corner or edge, ..., point): numpy works
    fastest along long rows.
    """
    solids = solid if isinstance(solid, tuple) else (solid,)
    tie = patch_geometry(patches).eps
    own, first = np.unique(a, return_inverse=True)
    points, weights = sample_points(patches, own, order)                 # (u, p, 3), (u, p)
    p = points.shape[1]
    cones = [_silhouette(s, points.reshape(-1, 3).T, tie) for s in solids]
    planes = np.concatenate([planes for planes, _ in cones], axis=1)     # (3, e, u p)
    # one column per (pair, point) where the point sees b's front
    column = np.arange(len(a) * p)
    pair = column // p
    at = first[pair] * p + column % p
    x = points.reshape(-1, 3)[at].T
    r = patch_geometry(patches).coordinates[:, :, b[pair]] - x[:, None]  # (3, k, m)
    sees = _dot3(r[:, 0], patches.normals[b[pair]].T) < -tie
    r, column, at = r[..., sees], column[sees], at[sees]
    planes = planes[:, :, at]                                           # (3, e, m)
    # b's corners against the cones' planes; b wholly outside one of them: no shadow
    d = _dot3(planes[:, :, None], r[:, None])                            # (e, k, m)
    near = ~(d > tie).all(axis=1).any(axis=0)
    d, r, column, at, planes = d[..., near], r[..., near], column[near], at[near], planes[..., near]
    d_next = np.roll(d, -1, axis=1)
    # an edge of b lying in a cone plane counts where b is on the cone's side of it; the
    # cone's own edge there does not (strict inequality below): a shared boundary once
    used = (planes != 0).any(axis=0)                                    # (e, m); unused: zero
    small = (np.abs(d) <= tie) & used[:, None]
    if small.any():
        lying = np.nonzero(small & np.roll(small, -1, axis=1))
        away = np.where(d.sum(axis=1)[lying[0], lying[2]] > 0, 1.0, -1.0)
        d[lying], d_next[lying] = away, away
    r_next = np.roll(r, -1, axis=1)
    segments = [_segments_inside(r, r_next, d, d_next, tie)]
    # each cone's edges against the pyramid from x through b (inside negative: b runs
    # counter-clockwise seen from its front) and the other cones, where b is not wholly
    # inside them all
    cut = np.flatnonzero((d > tie).any(axis=(0, 1)))
    pyramid = _unit3(_cross3(r[..., cut], r_next[..., cut]))             # (3, k, c)
    start = 0
    for k, (_, ends) in enumerate(cones):
        width = ends.shape[1] // 2
        others = np.r_[0:start, start + width:planes.shape[1]]
        start += width
        bounds = np.concatenate([pyramid, planes[:, others][..., cut]], axis=1)
        ends = ends[:, :, at[cut]]                                      # (3, 2e, c)
        e = _dot3(bounds[:, :, None], ends[:, None])                     # (planes, 2e, c)
        # a triangle's repeated corner or an unused cone plane is zero: it bounds nothing
        e = np.where((bounds != 0).any(axis=0)[:, None], e, -1.0)
        owner, s0, s1 = _segments_inside(ends[:, :width], ends[:, width:], e[:, :width],
                                         e[:, width:], -tie)
        segments.append((cut[owner], s0, s1))
    owner = np.concatenate([s[0] for s in segments])
    normal = patches.normals[a[column[owner] // p]].T
    terms = _lambert_terms(np.concatenate([s[1] for s in segments], axis=1),
                           np.concatenate([s[2] for s in segments], axis=1), normal)
    total = np.zeros(len(a) * p)
    total[column] = np.bincount(owner, weights=terms, minlength=len(column)) / (-2 * np.pi)
    per_patch = (total.reshape(len(a), p) * weights[first]).sum(axis=1)
    return per_patch * patches.areas[a]


def _segments_inside(start, end, d0, d1, level):
    """The parts of segments inside convex regions, for Lambert's formula.

    Parameters
    ----------
    start, end : (3, s, m) float
        Segment ends, s per region.
    d0, d1 : (c, s, m) float
        Signed distances of the ends from each region's c planes.
    level : float
        Inside is where every distance is <= level.

    Returns
    -------
    owner : (t,) int
        Which of the m regions each part belongs to.
    p, q : (3, t) float
        The parts' ends.
    """
    out0, out1 = d0 > level, d1 > level
    missed = (out0 & out1).any(axis=0)
    crosses = (out0 != out1).any(axis=0) & ~missed                       # (s, m)
    whole = np.flatnonzero(~missed & ~crosses)
    cut = np.flatnonzero(crosses)
    # (take is several times faster than fancy indexing here)
    lo, hi = _inside(d0.reshape(len(d0), -1).take(cut, axis=1), d1.reshape(len(d1), -1).take(cut, axis=1))
    keep = hi > lo
    cut, lo, hi = cut[keep], lo[keep], hi[keep]
    start, end = start.reshape(3, -1), end.reshape(3, -1)
    s0, s1 = start.take(cut, axis=1), end.take(cut, axis=1)
    m = d0.shape[2]
    return (np.concatenate([whole % m, cut % m]),
            np.concatenate([start.take(whole, axis=1), s0 + lo * (s1 - s0)], axis=1),
            np.concatenate([end.take(whole, axis=1), s0 + hi * (s1 - s0)], axis=1))


def _silhouette(solid, x, tie):
    """The cone from each point through the solid, bounded by the planes through the point
    and the silhouette edges (those between a face that faces the point and one that
    does not).

    Parameters
    ----------
    x : (3, q) float
    tie : float
        Distance below which a point counts as lying in a face's plane.

    Returns
    -------
    planes : (3, e, q) float
        Unit normals through each point, the solid on their negative side (zero: unused).
    ends : (3, 2 e, q) float
        The silhouette edges relative to the point, their starts then their ends, ordered
        counter-clockwise seen from it (as the shadow is traced); zero where unused.
    """
    front = solid.normals @ x - solid.offsets[:, None] > tie                   # (f, q)
    rim = front[solid.edge_faces[:, 0]] != front[solid.edge_faces[:, 1]]  # (edges, q)
    width = max(1, int(rim.sum(axis=0).max(initial=0)))
    pick = np.argsort(~rim, axis=0, kind="stable")[:width]               # silhouette first
    used = np.take_along_axis(rim, pick, axis=0)                         # (e, q)
    start = solid.edges[:, 0].T[:, pick] - x[:, None]                    # (3, e, q)
    end = solid.edges[:, 1].T[:, pick] - x[:, None]
    normal = _cross3(start, end)
    turn = _dot3(normal, (solid.centre[:, None] - x)[:, None]) > 0
    start, end = np.where(turn, end, start), np.where(turn, start, end)
    planes = np.where(used, _unit3(np.where(turn, -normal, normal)), 0.0)
    return planes, np.concatenate([np.where(used, start, 0.0), np.where(used, end, 0.0)], axis=1)


def _lambert_terms(p, q, normal):
    """(s,) Lambert's contour terms of segments p -> q (relative to the point, (3, s)) for
    differential areas of these normals (3, s): the angle each subtends times the normal's
    part along the normal of its plane."""
    cross = _cross3(p, q)
    norm = np.sqrt(_dot3(cross, cross))
    angle = np.arctan2(norm, _dot3(p, q))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(norm > 0, angle * _dot3(cross, normal) / norm, 0.0)


def _dot3(a, b):
    """Dot products over the first axis (3, ...), broadcasting."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross3(a, b):
    """Cross products over the first axis (3, ...)."""
    return np.stack([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _unit3(v):
    """Vectors (3, ...) scaled to length 1; zero where they are zero."""
    length = np.sqrt(_dot3(v, v))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(length > 1e-300, v / length, 0.0)
