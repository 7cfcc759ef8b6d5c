"""Links of hierarchical radiosity (Hanrahan, Salzman & Aupperle 1991) and their oracles.

A link carries light from a source node ``s`` to a receiver node ``r`` of the patches'
quadtrees (:class:`prosim.patches.Hierarchy`):

    r gathers  rho_r F_rs V_rs B_s

with ``F_rs`` the form factor from ``r`` to ``s`` averaged over ``r``'s area, and ``V_rs``
the share of it that nothing blocks. Both are estimated in batches, never one link at a
time:

* ``F_rs`` is exact for the unoccluded pair: :func:`prosim.formfactors.analytic.
  unoccluded_exchange` on the nodes' polygons (the contour integral where the nodes are
  close, clipped where one straddles the other's plane; the Gauss product rule of the kernel
  only where its error bound is under ``FACTOR_TOL``), to ``FACTOR_DIGITS`` digits (within
  1e-6 relative: far below what the shadow rays resolve). Exact factors make a closed
  box's rows sum to 1 at any level (to 1e-9), so the furnace holds for any refinement.
* ``V_rs`` is the share of ``VISIBILITY_ORDER``\\ :sup:`2` shadow rays that reach: Gauss
  points of ``r`` paired with the mirrored Gauss points of ``s`` (point k of one with point
  k' of the other, k -> k' an involution, so the segments of ``V_sr`` are those of ``V_rs``
  and visibility is reciprocal), each ray started ``offset`` off its surface as the other
  ray-casting methods do (Embree works in single precision). Only segments whose two ends
  face each other count.
* ``spread_rs``: how much the point-to-polygon factor to ``s`` varies over ``r``'s Gauss
  points (max - min), the bound on the factor's own error that the ``"error"`` oracle uses.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..formfactors.analytic import unoccluded_exchange
from ..formfactors.polygons import clip_to_front, front_point_to_polygon
from ..formfactors.sampling import sample_points
from ..formfactors.visibility import Visibility
from ..patches.hierarchy import Hierarchy
from ..records import Patches

VISIBILITY_ORDER = 4     # 4 x 4 shadow rays per link
FACTOR_TOL = 1e-9        # kernel rule allowed where its error bound is under this
FACTOR_DIGITS = 10       # of the contour integrals: within 1e-6 relative, twice as fast as 12
CHUNK = 50_000           # links estimated per batch (bounds the (b, 16, 4, 3) arrays)


@dataclass(frozen=True)
class Links:
    """Links between nodes of a hierarchy.

    Attributes
    ----------
    receiver, source : (k,) int
        Node indices (into the hierarchy's nodes).
    factor : (k,) float
        F_rs, the unoccluded form factor from the receiver to the source, averaged over the
        receiver's area.
    visibility : (k,) float
        V_rs in [0, 1], the share of shadow rays between them that reach.
    spread : (k,) float
        Max - min of the point-to-polygon factor over the receiver's sample points.
    """

    receiver: np.ndarray
    source: np.ndarray
    factor: np.ndarray
    visibility: np.ndarray
    spread: np.ndarray

    def __post_init__(self):
        for name, dtype in (("receiver", np.int64), ("source", np.int64), ("factor", float),
                            ("visibility", float), ("spread", float)):
            value = np.array(getattr(self, name), dtype=dtype)
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    def __len__(self) -> int:
        return len(self.receiver)

    @property
    def transfer(self) -> np.ndarray:
        """(k,) float: F_rs V_rs, what each link's receiver gathers per unit source radiosity."""
        return self.factor * self.visibility

    def select(self, keep) -> "Links":
        """The links at ``keep`` (any numpy index)."""
        return Links(self.receiver[keep], self.source[keep], self.factor[keep],
                     self.visibility[keep], self.spread[keep])

    @staticmethod
    def join(parts) -> "Links":
        """The links of several records, one after another."""
        parts = list(parts)
        return Links(*(np.concatenate([getattr(p, f) for p in parts]) for f in
                       ("receiver", "source", "factor", "visibility", "spread")))

    @staticmethod
    def empty() -> "Links":
        return Links(np.zeros(0, int), np.zeros(0, int), np.zeros(0), np.zeros(0), np.zeros(0))


def node_patches(hierarchy: Hierarchy) -> Patches:
    """Every node of ``hierarchy`` (inner nodes too) as a patch, node i = patch i, with its
    patch's material: what the batched form-factor code works on."""
    p = hierarchy.patches
    return Patches.from_corners(hierarchy.vertices, hierarchy.corners,
                                p.material[hierarchy.patch], p.materials, name=p.name)


def estimate(hierarchy: Hierarchy, nodes: Patches, receiver, source,
             visibility: Visibility | None = None) -> Links:
    """Links for the node pairs (receiver[i], source[i]), their factors, visibilities and
    spreads estimated in batches; pairs that exchange nothing (facing away, or every shadow
    ray blocked) are left out.

    Parameters
    ----------
    hierarchy : Hierarchy
    nodes : Patches
        :func:`node_patches` of ``hierarchy``.
    receiver, source : (b,) int
    visibility : Visibility, optional
        Shadow rays against ``hierarchy.patches`` (default: its cached one).
    """
    receiver = np.asarray(receiver, dtype=np.int64)
    source = np.asarray(source, dtype=np.int64)
    vis = Visibility.of(hierarchy.patches) if visibility is None else visibility
    parts = []
    for lo in range(0, len(receiver), CHUNK):
        r, s = receiver[lo:lo + CHUNK], source[lo:lo + CHUNK]
        exchange = unoccluded_exchange(nodes, r, s, FACTOR_TOL, digits=FACTOR_DIGITS)[0]
        seen = exchange > 0
        r, s = r[seen], s[seen]
        factor = exchange[seen] / nodes.areas[r]
        v, spread = _visibility_and_spread(nodes, r, s, vis)
        live = v > 0
        parts.append(Links(r[live], s[live], factor[live], v[live], spread[live]))
    return Links.join(parts) if parts else Links.empty()


def _visibility_and_spread(nodes: Patches, r, s, vis: Visibility):
    """(b,) share of reaching shadow rays and (b,) spread of the point factor over r."""
    b = len(r)
    if not b:
        return np.zeros(0), np.zeros(0)
    # the points of the nodes these links use, once per node (far fewer than links)
    used, index = np.unique(np.r_[r, s], return_inverse=True)
    points = sample_points(nodes, used, VISIBILITY_ORDER)[0]          # (u, q, 3)
    pr = points[index[:b]]                                            # (b, q, 3)
    ps = points[index[b:], ::-1]                                      # mirrored: an involution
    q = pr.shape[1]
    nr = np.broadcast_to(nodes.normals[r][:, None, :], pr.shape)
    ns = np.broadcast_to(nodes.normals[s][:, None, :], ps.shape)
    share = shadow_share(pr, nr, ps, ns, vis)
    # r's points share its plane, so s is clipped to the front of it once per link
    front = clip_to_front(nodes.polygons(s), nodes.centroids[r], nodes.normals[r])
    point = front_point_to_polygon(pr.reshape(-1, 3), nr.reshape(-1, 3),
                                   np.repeat(front, q, axis=0)).reshape(b, q)
    return share, point.max(axis=1) - point.min(axis=1)


def shadow_share(pr, nr, ps, ns, visibility: Visibility, weights=None) -> np.ndarray:
    """(b,) float: of the segments from ``pr[:, k]`` to ``ps[:, k]`` (b, q, 3) whose ends
    face each other (by the normals ``nr``, ``ns``), the share nothing blocks, each
    segment counted by ``weights`` (b, q) times its kernel where given (else once); 1
    where no segment's ends face each other (slivers: the factor is trusted)."""
    counted, reached = segment_light(pr, nr, ps, ns, visibility, weights)
    return np.where(counted > 0, reached / np.where(counted > 0, counted, 1), 1.0)


def segment_light(pr, nr, ps, ns, visibility: Visibility, weights=None):
    """(b,) counted and (b,) reached: per row, the sum over the segments whose ends face
    each other of their count (``weights`` times the kernel where given, else 1), and the
    same sum over those that nothing blocks (see :func:`shadow_share`)."""
    b, q = pr.shape[:2]
    if not b:
        return np.zeros(0), np.zeros(0)
    x, y = pr.reshape(-1, 3), ps.reshape(-1, 3)
    nx, ny = nr.reshape(-1, 3), ns.reshape(-1, 3)
    d = y - x
    valid = (np.einsum("ij,ij->i", d, nx) > 0) & (np.einsum("ij,ij->i", d, ny) < 0)
    clear = np.zeros(len(x), bool)
    cast = np.flatnonzero(valid)
    if len(cast):
        clear[cast] = visibility.unblocked(x[cast] + visibility.offset * nx[cast],
                                           y[cast] + visibility.offset * ny[cast])
    if weights is None:
        return valid.reshape(b, q).sum(axis=1) * 1.0, clear.reshape(b, q).sum(axis=1) * 1.0
    r2 = np.einsum("ij,ij->i", d, d)
    kernel = np.where(valid, np.einsum("ij,ij->i", d, nx) * -np.einsum("ij,ij->i", d, ny)
                      / np.maximum(r2, 1e-300) ** 2, 0.0) * weights.ravel()
    return kernel.reshape(b, q).sum(axis=1), np.where(clear, kernel, 0.0).reshape(b, q).sum(axis=1)


def initial_pairs(patches: Patches) -> tuple[np.ndarray, np.ndarray]:
    """Every ordered pair of distinct patches, (n (n - 1),) int each: the start without
    clusters (``clusters=False``; clusters start from far fewer). Pairs that cannot see
    each other are dropped by :func:`estimate`."""
    n = patches.n
    i, j = np.divmod(np.arange(n * n), n)
    other = i != j
    return i[other], j[other]
