"""``nishita``: exact shadows of convex occluders (Nishita & Nakamae 1985) on analytic factors.

For a pair of patches i, j the unoccluded factor comes from ``analytic``; what a convex solid
P standing between them hides is subtracted:

    A_i F_ij = A_i F_ij(unoccluded) - A_i sum_x w_x sum_f L_x(f ∩ cone_x(j))

over Gauss points x of patch i (weights w_x) and the faces f of P that face x, where
cone_x(j) is the pyramid from x through j and L_x is Lambert's point-to-polygon factor: seen
from x, the faces of a convex solid that face it cover its shadow exactly once, so the shadow
of P on j is computed exactly at every x. The only approximation is the outer quadrature
over patch i, and its error does not pile up in row sums: at each point x what j loses is
what P's faces gain, so a row sums to 1 up to the quadrature error of x -> L_x(P), a smooth
function. Where else (P reaches behind j's plane, two solids in one pair's way, a surface
that is not convex, the back of a transmitting patch) the pair falls back to ``raycast``'s
visibility estimate; ``cost`` counts those pairs.

Which surfaces are convex solids, enclosures or neither: :mod:`prosim.formfactors.occluders`.

Parameters
----------
order : int, default 3 (2 with PROSIM_QUICK=1)
    order x order Gauss points on patch i for the shadows.
swap : bool, default False
    Integrate the shadows over the other patch of each pair (j > i) instead: the same exact
    shadows with the quadrature's kinks elsewhere, an independent check of the quadrature.
tol : float, default 1e-12
    ``analytic``'s tolerance for the unoccluded factors.
fallback_samples : int, default 16
    Ray pairs per patch pair where the shadows cannot be done exactly.

Accuracy (declared): exact (as ``analytic``) for pairs nothing blocks; for pairs a convex
solid blocks, the error of an order-3 Gauss rule over a function with kinks (where a shadow
edge crosses a corner of j): ~1e-5 relative, falling as order^-2 or faster. Rows sum to 1
within 1e-6 in closed scenes whose occluders are convex. Reciprocity is exact.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

import numpy as np

from .analytic import unoccluded_exchange
from .base import FormFactorError, PairwiseMethod, quick
from .occluders import Occluders, may_block
from .polygons import clip_to_front, point_to_polygon
from .raycast import RayCast
from .sampling import sample_points


SIDES = ("row", "lower", "higher")


@dataclass(frozen=True)
class Nishita(PairwiseMethod):
    order: int = field(default_factory=lambda: 2 if quick() else 3)
    side: str = "lower"
    tol: float = 1e-12
    fallback_samples: int = 16

    name: ClassVar[str] = "nishita"
    handles_occlusion: ClassVar[bool] = True

    def __post_init__(self):
        if not (isinstance(self.order, (int, np.integer)) and 1 <= self.order <= 16):
            raise FormFactorError(f"nishita: order is {self.order!r}; give an integer 1 to 16")
        if self.side not in SIDES:
            raise FormFactorError(f"nishita: side {self.side!r} is not one of {', '.join(SIDES)}")
        if not (isinstance(self.fallback_samples, (int, np.integer)) and self.fallback_samples >= 1):
            raise FormFactorError(f"nishita: fallback_samples is {self.fallback_samples!r}; "
                                  "give an integer >= 1")

    def _exchange(self, patches, i, j, back=False):
        unoccluded, seen = unoccluded_exchange(patches, i, j, self.tol, back=back)
        own = self.side == "row" and not back
        values = np.stack([unoccluded, unoccluded]) if own else unoccluded[None].copy()
        live = np.flatnonzero(unoccluded > 0)
        li, lj = i[live], j[live]
        occluders = Occluders.of(patches)
        poly = patches.polygons()
        pi, pj, ni, nj = poly[li], poly[lj], patches.normals[li], patches.normals[lj]
        # which convex solids and other surfaces may stand in each pair's way
        candidates = [~(np.isin(li, s.patches) | np.isin(lj, s.patches))
                      & may_block(s.corners, pi, pj, ni, nj) for s in occluders.convex]
        others = np.zeros(len(live), bool)
        for corners in occluders.other:
            others |= may_block(corners, pi, pj, ni, nj)
        convex_count = np.sum(candidates, axis=0) if candidates else np.zeros(len(live), int)
        fallback = others | (convex_count > 1) | (back & (convex_count > 0))
        eps = 1e-9 * float(np.ptp(patches.vertices, axis=0).max())
        counts = {"pairs": seen, "hidden pairs": 0, "shadowed pairs": 0}
        for solid, hit in zip(occluders.convex, candidates):
            sel = np.flatnonzero(hit & ~fallback)
            # the solid must lie wholly in front of both planes, so that its shadow on either
            # patch is that of the whole solid
            heights = np.minimum(_heights(solid.corners, patches, li[sel]),
                                 _heights(solid.corners, patches, lj[sel]))
            fallback[sel[heights < -eps]] = True
            sel = sel[heights >= -eps]
            hidden = _wholly_hidden(solid, pi[sel], pj[sel])
            values[:, live[sel[hidden]]] = 0.0
            sel = sel[~hidden]
            counts["hidden pairs"] += int(hidden.sum())
            counts["shadowed pairs"] += len(sel)
            if not len(sel):
                continue
            a, b = li[sel], lj[sel]
            if own:
                values[0, live[sel]] -= _blocked(patches, solid, a, b, self.order)
                values[1, live[sel]] -= _blocked(patches, solid, b, a, self.order)
            elif self.side == "higher":
                values[0, live[sel]] -= _blocked(patches, solid, b, a, self.order)
            else:
                values[0, live[sel]] -= _blocked(patches, solid, a, b, self.order)
        fall = np.flatnonzero(fallback)
        counts["fallback pairs"], counts["rays"] = len(fall), 0
        if len(fall):
            raycast = RayCast(samples=self.fallback_samples, seed=0)
            values[:, live[fall]], c = raycast._exchange(patches, li[fall], lj[fall], back=back)
            counts["rays"] = c["rays"]
        values = np.maximum(values, 0.0)
        return (values if own else values[0]), counts


def _heights(corners, patches, index):
    """(m,) the lowest of the corners over each patch's plane."""
    return np.einsum("bcx,bx->bc", corners[None] - patches.centroids[index][:, None],
                     patches.normals[index]).min(axis=1)


def _segments_hit(solid, start, end):
    """(...) bool: whether each segment passes through the inside of the convex solid
    (Cyrus-Beck against its face planes). start, end: (..., 3)."""
    offsets = np.einsum("fx,fx->f", solid.normals, solid.centroids)
    da = start @ solid.normals.T - offsets                    # > 0: outside that face's plane
    db = end @ solid.normals.T - offsets
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(da != db, da / (da - db), 0.0)
    enter = np.where((da > 0) & (db <= 0), t, 0.0).max(axis=-1)
    leave = np.where((db > 0) & (da <= 0), t, 1.0).min(axis=-1)
    missed = ((da > 0) & (db > 0)).any(axis=-1)
    return ~missed & (enter < leave - 1e-12)


def _wholly_hidden(solid, poly_i, poly_j):
    """(b,) bool: the solid hides all of j from all of i. For a convex solid it is enough
    that it hides every corner of j from every corner of i: the points of i hidden from a
    point form a convex set, and so do those of j."""
    start = np.repeat(poly_i[:, :, None], poly_j.shape[1], axis=2)
    end = np.repeat(poly_j[:, None], poly_i.shape[1], axis=1)
    return _segments_hit(solid, start, end).all(axis=(1, 2))


def _blocked(patches, solid, a, b, order):
    """A_a times what ``solid`` hides of patch b from patch a, (m,), by Gauss points on a."""
    points, weights = sample_points(patches, a, order)                  # (m, p, 3), (m, p)
    m, p, _ = points.shape
    x = points.reshape(-1, 3)
    normal = np.repeat(patches.normals[a], p, axis=0)
    # the part of the receiver in front of each point (k + 1 corners)
    receiver = clip_to_front(np.repeat(patches.polygons(b), p, axis=0), x, normal)
    total = np.zeros(m * p)
    # wholly hidden from the point: the shadow is the receiver itself
    hidden = _segments_hit(solid, x[:, None], receiver).all(axis=1)
    total[hidden] = point_to_polygon(x[hidden], normal[hidden], receiver[hidden])
    rest = np.flatnonzero(~hidden)
    x, normal, receiver = x[rest], normal[rest], receiver[rest]
    # faces of the solid that face each point, and whose cones may meet the receiver's
    centre = receiver.mean(axis=1)
    to_receiver = centre - x
    dist_r = np.linalg.norm(to_receiver, axis=1)
    radius_r = np.linalg.norm(receiver - centre[:, None], axis=2).max(axis=1)
    half_r = _half_angle(radius_r, dist_r)
    planes = _pyramid(x, receiver)
    for f in range(len(solid.faces)):
        to_face = solid.centroids[f] - x
        dist_f = np.linalg.norm(to_face, axis=1)
        cos = np.einsum("kx,kx->k", to_face, to_receiver) / np.maximum(dist_f * dist_r, 1e-300)
        near = np.arccos(np.clip(cos, -1, 1)) < _half_angle(solid.radii[f], dist_f) + half_r
        sel = np.flatnonzero((to_face @ solid.normals[f] < 0) & near)   # and facing the point
        if not len(sel):
            continue
        polygon = np.broadcast_to(solid.faces[f], (len(sel),) + solid.faces[f].shape)
        for k in range(planes.shape[1]):
            polygon = clip_to_front(polygon, x[sel], planes[sel, k])
        total[rest[sel]] += point_to_polygon(x[sel], normal[sel], polygon)
    per_patch = (total.reshape(m, p) * weights).sum(axis=1)
    return per_patch * patches.areas[a]


def _half_angle(radius, distance):
    """Half the angle a ball of this radius subtends at this distance (pi from inside it)."""
    inside = radius >= distance
    return np.where(inside, np.pi, np.arcsin(np.clip(radius / np.where(inside, 1.0, distance), 0, 1)))


def _pyramid(x, polygons):
    """(b, k, 3) normals of the planes through each point and the edges of its polygon,
    oriented towards the polygon's inside (the pyramid from the point through it). A
    repeated corner gives a zero normal: that plane keeps everything."""
    r = polygons - x[:, None]
    planes = np.cross(r, np.roll(r, -1, axis=1))
    inside = polygons.mean(axis=1) - x
    sign = np.sign(np.einsum("bkx,bx->bk", planes, inside))
    return planes * np.where(sign == 0, 1.0, sign)[..., None]
