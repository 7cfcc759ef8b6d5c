"""Links with a cluster at one end or both: light leaves and reaches clusters by the
orientations and places of their patches (Smits, Arvo & Greenberg 1994).

For a link from source end S to receiver end R (a cluster, or a node of a patch's
quadtree) with centres c_S and c_R, each member patch i of R gathers, per unit area,

    H_i += coupling  *  g_i  *  sum over j in S of e_j B_j

    g_i = max(-n_i . u_i, 0) / |c_i - c_S|^2      u_i: unit, from c_S to i's centroid c_i
    e_j = A_j max(-n_j . u_j, 0) / |c_j - c_R|^2  u_j: unit, from c_R to c_j

a rank-one (cross) approximation of the kernel cos cos / (pi r^2) between every member
pair: each member's own orientation and distance to the other end's centre, so a patch
that faces away gets nothing and the nearer part of a cluster gets more. The sum over j is
one per link, so a link costs its two ends' member counts, not their product. The
``coupling`` makes the link's whole power for unit radiosities the one a SAMPLES x SAMPLES
rule of the kernel between the ends' sample points gives, times the share of shadow rays
between them that reach (``visibility``), and each member is weighted by its own share
v of rays to the other end's sample points, g_i v_i and e_j v_j (so a member that the
others hide, a lamp inside a lampshade, gets and sends nothing: :func:`_member_visibility`).
Member pair by member pair the transfer is the same both ways (A_i g_i e_j = A_j g'_j
e'_i), and so are the rule and the rays: links with clusters are reciprocal.

Why not an isotropic cluster (Sillion 1995): a cluster's patches that face away from the
receiver must send it nothing, or the back of a wall lights the room behind it; the
orientations cost one dot product per member and link. Measured on a 6 x 6 x 6 cube at the
admissible distance, the centres alone (no rule) overestimated links by up to a half and
by 9 % in the mean; the rule's error is within 10 % per link and 0.1 % in the mean.

Links whose ends are too close for this (their bounding spheres nearer than
``ADMISSIBLE`` times the sum of the radii) are never made: they are opened at once
(:func:`open_near`), down to pairs of nodes, whose links are exact (:mod:`.links`).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from scipy import sparse

from ..formfactors.sampling import sample_points
from ..geometry import polygon_geometry
from ..formfactors.visibility import Visibility
from ..patches.hierarchy import Hierarchy
from .clusters import Clusters, spans
from .links import node_patches, shadow_share

ADMISSIBLE = 2.0    # centres at least this times the sum of the radii apart
MEMBER_RAYS = 16    # shadow rays from each member of an end to the other end's samples
CHUNK = 4096        # links estimated per batch (bounds the (b, 16, 16, 3) kernel arrays)


@dataclass(frozen=True)
class ClusterLinks:
    """Links with a cluster at one end or both (ends: node >= 0, cluster ~e < 0).

    Attributes
    ----------
    receiver, source : (k,) int
        Ends.
    visibility : (k,) float
        V_RS in [0, 1].
    direction : (k, 3) float
        Unit vector from the source's centre to the receiver's.
    distance : (k,) float
        Between the centres.
    coupling : (k,) float
        The visible exchange the kernel's rule gives (power for unit radiosities) over
        the rank-one weights' ``sum_i A_i g_i v_i  sum_j e_j v_j``.
    members_r, members_s : (k,) int
        How many members each link's receiver and source have.
    seen_r, seen_s : (sum members_r,), (sum members_s,) float
        Each member's own visibility v of the other end (link by link, members in
        :meth:`Ends.members` order): the kernel-weighted share of ``MEMBER_RAYS`` shadow
        rays from its centroid to the other end's sample points that reach.
    node_r, node_s : (sum members_r,), (sum members_s,) int
        The members (nodes), in the same order.
    weight_r, weight_s : (sum members_r,), (sum members_s,) float
        Their rank-one weights g_i and e_j (see the module docstring). Kept with the links
        because every sweep and every round of refinement reads them (:func:`operators`),
        and the ends' members and places never change.
    """

    receiver: np.ndarray
    source: np.ndarray
    visibility: np.ndarray
    direction: np.ndarray
    distance: np.ndarray
    coupling: np.ndarray
    members_r: np.ndarray
    members_s: np.ndarray
    seen_r: np.ndarray
    seen_s: np.ndarray
    node_r: np.ndarray
    node_s: np.ndarray
    weight_r: np.ndarray
    weight_s: np.ndarray

    def __post_init__(self):
        for name, dtype in (("receiver", np.int64), ("source", np.int64),
                            ("visibility", float), ("direction", float), ("distance", float),
                            ("coupling", float), ("members_r", np.int64),
                            ("members_s", np.int64), ("seen_r", float), ("seen_s", float),
                            ("node_r", np.int64), ("node_s", np.int64), ("weight_r", float),
                            ("weight_s", float)):
            value = np.array(getattr(self, name), dtype=dtype)
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    def __len__(self) -> int:
        return len(self.receiver)

    def select(self, keep) -> "ClusterLinks":
        """The links at ``keep`` (any numpy index), their members with them."""
        keep = np.arange(len(self))[keep]
        members = {}
        for count, side in ((self.members_r, "_r"), (self.members_s, "_s")):
            start = np.cumsum(count) - count
            at = spans(start[keep], count[keep])
            for name in MEMBER_FIELDS:
                members[name + side] = getattr(self, name + side)[at]
        return ClusterLinks(*(getattr(self, f)[keep] for f in FIELDS),
                            **members)

    @staticmethod
    def join(parts) -> "ClusterLinks":
        parts = list(parts)
        return ClusterLinks(*(np.concatenate([getattr(p, f) for p in parts])
                              for f in FIELDS + RAGGED))

    @staticmethod
    def empty() -> "ClusterLinks":
        return ClusterLinks(np.zeros(0, int), np.zeros(0, int), np.zeros(0),
                            np.zeros((0, 3)), np.zeros(0), np.zeros(0), np.zeros(0, int),
                            np.zeros(0, int), np.zeros(0), np.zeros(0), np.zeros(0, int),
                            np.zeros(0, int), np.zeros(0), np.zeros(0))


FIELDS = ("receiver", "source", "visibility", "direction", "distance", "coupling",
          "members_r", "members_s")
MEMBER_FIELDS = ("seen", "node", "weight")          # per member, of either end
RAGGED = tuple(f + side for f in MEMBER_FIELDS for side in ("_r", "_s"))   # field order


@dataclass(frozen=True)
class Ends:
    """Geometry of both kinds of ends, looked up by the one-integer code.

    Attributes
    ----------
    clusters : Clusters
    hierarchy : Hierarchy
    center : (N, 3) float, radius : (N,) float
        Of the hierarchy's nodes' bounding boxes.
    area : (N,) float, centroid : (N, 3) float
        Of the hierarchy's nodes.
    """

    clusters: Clusters
    hierarchy: Hierarchy
    center: np.ndarray
    radius: np.ndarray
    area: np.ndarray
    centroid: np.ndarray

    @classmethod
    def of(cls, clusters: Clusters, hierarchy: Hierarchy) -> "Ends":
        v, corners = hierarchy.vertices, hierarchy.corners
        points = v[np.maximum(corners, 0)]
        points = np.where((corners >= 0)[..., None], points, points[:, :1])
        low, high = points.min(axis=1), points.max(axis=1)
        _, area, centroid = polygon_geometry(v, corners)
        return cls(clusters, hierarchy, (low + high) / 2,
                   np.linalg.norm(high - low, axis=1) / 2, area, centroid)

    @cached_property
    def nodes(self):
        """The hierarchy's nodes as Patches (:func:`prosim.hierarchical.links.node_patches`),
        made once: every batch of sample points reads them."""
        return node_patches(self.hierarchy)

    def centers(self, ends) -> np.ndarray:
        ends = np.asarray(ends)
        return np.where((ends < 0)[:, None], self.clusters.center[np.maximum(~ends, 0)],
                        self.center[np.maximum(ends, 0)])

    def radii(self, ends) -> np.ndarray:
        ends = np.asarray(ends)
        return np.where(ends < 0, self.clusters.radius[np.maximum(~ends, 0)],
                        self.radius[np.maximum(ends, 0)])

    def members(self, ends) -> tuple[np.ndarray, np.ndarray]:
        """(which, node) for every member of every end, end by end: a cluster's patches
        (each the root node of its quadtree), or the node itself."""
        ends = np.asarray(ends, dtype=np.int64)
        cluster = np.flatnonzero(ends < 0)
        which, patch = self.clusters.members(~ends[cluster])
        node = np.flatnonzero(ends >= 0)
        which, member = np.r_[cluster[which], node], np.r_[patch, ends[node]]
        order = np.argsort(which, kind="stable")
        return which[order], member[order]

    def samples(self, ends) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(b, SAMPLES, 3) sample points, their normals, and (b, SAMPLES) the share of the
        end's area each stands for."""
        ends = np.asarray(ends, dtype=np.int64)
        points = np.empty((len(ends),) + self.clusters.points.shape[1:])
        normals = np.empty_like(points)
        weights = np.empty(points.shape[:2])
        cluster = ends < 0
        weights[cluster] = self.clusters.weights[~ends[cluster]]
        points[cluster] = self.clusters.points[~ends[cluster]]
        normals[cluster] = self.clusters.normals[~ends[cluster]]
        node = np.flatnonzero(~cluster)
        if len(node):
            points[node], weights[node] = sample_points(self.nodes, ends[node], 4)
            normals[node] = self.nodes.normals[ends[node]][:, None, :]
        return points, normals, weights

    def near(self, receiver, source) -> np.ndarray:
        """(b,) bool: pairs too close for a cluster link (a cluster with itself is)."""
        gap = np.linalg.norm(self.centers(receiver) - self.centers(source), axis=1)
        return gap < ADMISSIBLE * (self.radii(receiver) + self.radii(source))


def patch_normals(hierarchy: Hierarchy) -> np.ndarray:
    """(N, 3) float: every node's normal (its patch's)."""
    return hierarchy.patches.normals[hierarchy.patch]


def member_weights(ends: Ends, receiver, source):
    """The rank-one weights of links (receiver[i], source[i]) (see the module docstring):
    ``(which, node, g)`` for every receiving member and ``(which, node, e)`` for every
    sending one, ``which`` indexing the links."""
    normals = patch_normals(ends.hierarchy)

    def side(end, other):
        which, node = ends.members(end)
        gap = ends.centroid[node] - ends.centers(other)[which]
        r2 = np.einsum("ij,ij->i", gap, gap)
        cos = -np.einsum("ij,ij->i", normals[node], gap) / np.sqrt(r2)
        return which, node, np.maximum(cos, 0) / r2

    w_r, n_r, g = side(receiver, source)
    w_s, n_s, e = side(source, receiver)
    return (w_r, n_r, g), (w_s, n_s, ends.area[n_s] * e)


def operators(links: ClusterLinks, ends: Ends):
    """The link operators of a sweep: ``emit`` (k, N), whose product with the nodes'
    radiosities B (N, 3) is each link's ``sum_j e_j B_j``, and ``gather`` (N, k), whose
    product with that is each node's irradiance from the links (``coupling g_i``)."""
    n_nodes = len(ends.hierarchy.corners)
    k = len(links)
    w_r, w_s = (np.repeat(np.arange(k), count) for count in (links.members_r, links.members_s))
    emit = sparse.csr_matrix((links.weight_s * links.seen_s, (w_s, links.node_s)),
                             shape=(k, n_nodes))
    gather = sparse.csr_matrix((links.weight_r * links.seen_r * links.coupling[w_r],
                                (links.node_r, w_r)), shape=(n_nodes, k))
    return emit, gather


def estimate(ends: Ends, receiver, source, visibility: Visibility) -> ClusterLinks:
    """Cluster links for the pairs (receiver[i], source[i]) (none near: see
    :func:`open_near`), their coupling from the kernel's rule and their shadow rays; pairs
    whose members all face away from the other end, or whose every shadow ray is
    blocked, are left out."""
    receiver = np.asarray(receiver, dtype=np.int64)
    source = np.asarray(source, dtype=np.int64)
    parts = []
    for lo in range(0, len(receiver), CHUNK):
        r, s = receiver[lo:lo + CHUNK], source[lo:lo + CHUNK]
        (w_r, n_r, g), (w_s, n_s, e) = member_weights(ends, r, s)
        facing = (np.bincount(w_r, weights=g, minlength=len(r)) > 0) & \
            (np.bincount(w_s, weights=e, minlength=len(r)) > 0)
        r, s = r[facing], s[facing]
        renumber = np.cumsum(facing) - 1
        (w_r, n_r, g), (w_s, n_s, e) = ((renumber[w][facing[w]], n[facing[w]], x[facing[w]])
                                        for w, n, x in ((w_r, n_r, g), (w_s, n_s, e)))
        pr, nr, wr = ends.samples(r)
        ps, ns, ws = ends.samples(s)
        share = shadow_share(pr, nr, ps[:, ::-1], ns[:, ::-1], visibility, wr * ws[:, ::-1])
        seen_r = _member_visibility(ends, w_r, n_r, g, (ps, ns, ws), visibility)
        seen_s = _member_visibility(ends, w_s, n_s, e, (pr, nr, wr), visibility)
        reach = np.bincount(w_r, weights=ends.area[n_r] * g * seen_r, minlength=len(r))
        send = np.bincount(w_s, weights=e * seen_s, minlength=len(r))
        exchange = _areas(ends, r) * _areas(ends, s) * _kernel_mean(pr, nr, wr, ps, ns, ws)
        seen = (reach > 0) & (send > 0)
        coupling = np.where(seen, share * exchange / np.where(seen, reach * send, 1.0), 0.0)
        gap = ends.centers(r) - ends.centers(s)
        distance = np.linalg.norm(gap, axis=1)
        links = ClusterLinks(r, s, share, gap / distance[:, None], distance, coupling,
                             np.bincount(w_r, minlength=len(r)),
                             np.bincount(w_s, minlength=len(r)), seen_r, seen_s, n_r, n_s,
                             g, e)
        parts.append(links.select(coupling > 0))
    return ClusterLinks.join(parts) if parts else ClusterLinks.empty()


def _member_visibility(ends: Ends, which, node, weight, other, visibility: Visibility):
    """(M,) float: for each member ``node`` of link ``which``'s end, the kernel-weighted
    share of the MEMBER_RAYS shadow rays from its 2 x 2 Gauss points (each paired with a
    quarter of the targets, not its centroid alone: a member whose centre is covered, as
    by a small patch on it or a block standing on it, is not all hidden) to the other
    end's sample points ``other`` (points, normals, weights: (b, SAMPLES, 3),
    (b, SAMPLES, 3), (b, SAMPLES)) that reach; 1 where none of them faces it, and 1
    without rays for members of ``weight`` 0 (facing away: they count for nothing) and
    for an end of one member (a node: its v cancels in the coupling).

    Why per member and not only the link's share: a cluster's members can hide each other
    (a lamp inside a glass pyramid is hidden by the pyramid from everything outside it,
    the pyramid is not), and with one visibility for the whole link the hidden lamp shines
    out (measured on ``hollow_pyramid``: 22 % more light absorbed than emitted). The rays
    depend only on the member and the other end, so the links (R, S) and (S, R) cast the
    same ones and reciprocity holds. Why MEMBER_RAYS = 16 (every sample point): the
    link's total stays the share's, and the members' own rays only split it among them,
    so their noise moves light from one sender to another; measured on a lit box with a
    block inside at eps 1e-2, 4 rays lost 1.9 % of the power, 8 rays 1.4 %, 16 rays
    0.85 %. Members are cast for every link, not only where the link's share is under 1:
    a hidden member that no paired ray ends on (the lamp, small beside the pyramid) would
    shine out there (measured: 2.8 % more absorbed than emitted). Cost: ``room`` at eps
    1e-2 took 36.8 s against 25.8 s with one visibility per link (one run each, 11 M rays
    against 2 M); 8 rays a member saved only 2 s of it, most being the (M, 16) arrays."""
    seen = np.ones(len(node))
    alone = np.bincount(which, minlength=len(other[0]))[which] == 1
    cast = np.flatnonzero(~alone & (weight > 0))
    if not len(cast):
        return seen
    rank = (np.arange(len(which)) - np.searchsorted(which, which))[cast]  # place in its end
    which, node = which[cast], node[cast]
    points, normals, weights = other
    q = points.shape[1]
    ray = np.arange(MEMBER_RAYS)
    slots = (rank[:, None] + ray * (q // MEMBER_RAYS)) % q                 # (M, R)
    target = points[which[:, None], slots]
    starts = sample_points(ends.nodes, node, 2)[0]                         # (M, 4, 3)
    start = starts[:, ray % starts.shape[1]]
    own = np.broadcast_to(patch_normals(ends.hierarchy)[node][:, None, :], target.shape)
    seen[cast] = shadow_share(start, own, target, normals[which[:, None], slots], visibility,
                              weights[which[:, None], slots])
    return seen


def _areas(ends: Ends, end) -> np.ndarray:
    end = np.asarray(end)
    return np.where(end < 0, ends.clusters.area[np.maximum(~end, 0)],
                    ends.area[np.maximum(end, 0)])


def _kernel_mean(pr, nr, wr, ps, ns, ws) -> np.ndarray:
    """(b,) float: sum over k, l of wr_k ws_l max(cos, 0) max(cos, 0) / (pi r^2) between
    points ``pr[:, k]`` and ``ps[:, l]`` (b, q, 3), weights (b, q) summing to 1."""
    d = ps[:, None, :, :] - pr[:, :, None, :]                        # (b, q, q, 3)
    r2 = np.einsum("bklx,bklx->bkl", d, d)
    cos_r = np.einsum("bklx,bkx->bkl", d, nr)
    cos_s = -np.einsum("bklx,blx->bkl", d, ns)
    kernel = np.maximum(cos_r, 0) * np.maximum(cos_s, 0) / \
        (np.pi * np.maximum(r2, 1e-300) ** 2)
    return np.einsum("bkl,bk,bl->b", kernel, wr, ws)


def children(ends: Ends, end) -> tuple[np.ndarray, np.ndarray]:
    """(which, child) for the ends given: a cluster's two halves, or a cluster's patches
    where it has no halves, or a node's quadtree children (it must be split already)."""
    end = np.asarray(end, dtype=np.int64)
    c = ends.clusters
    cluster = np.flatnonzero(end < 0)
    halves = c.children[~end[cluster]]
    inner = halves[:, 0] >= 0
    which = [np.repeat(cluster[inner], 2)]
    child = [~halves[inner].ravel()]
    w, patch = c.members(~end[cluster[~inner]])
    which.append(cluster[~inner][w])
    child.append(patch)
    node = np.flatnonzero(end >= 0)
    kids = ends.hierarchy.children[end[node]]
    w, slot = np.nonzero(kids >= 0)
    which.append(node[w])
    child.append(kids[w, slot])
    which, child = np.concatenate(which), np.concatenate(child)
    order = np.argsort(which, kind="stable")
    return which[order], child[order]


def open_near(ends: Ends, receiver, source):
    """Pairs of ends with every near pair that has a cluster opened, down to pairs whose
    ends are far enough apart or both nodes: (node_r, node_s) for exact links and
    (cluster_r, cluster_s) for cluster links. A near pair opens its larger cluster (a node
    is never split for nearness: that is the light's business), the same one for (a, b)
    and (b, a), so the pairs come in both directions; a cluster paired with itself opens
    into every pair of its children, less a patch with itself."""
    receiver = np.asarray(receiver, dtype=np.int64)
    source = np.asarray(source, dtype=np.int64)
    node_pairs, cluster_pairs = [], []
    while len(receiver):
        both_nodes = (receiver >= 0) & (source >= 0)
        node_pairs.append((receiver[both_nodes], source[both_nodes]))
        receiver, source = receiver[~both_nodes], source[~both_nodes]
        near = ends.near(receiver, source)
        cluster_pairs.append((receiver[~near], source[~near]))
        receiver, source = receiver[near], source[near]
        if not len(receiver):
            break
        same = receiver == source
        # self pairs: every pair of children
        w, kid = children(ends, receiver[same])
        counts = np.bincount(w, minlength=int(same.sum()))
        squares = counts ** 2
        base = np.repeat(np.cumsum(counts) - counts, squares)
        local = np.arange(int(squares.sum())) - np.repeat(np.cumsum(squares) - squares,
                                                          squares)
        size = np.repeat(counts, squares)
        a, b = kid[base + local // size], kid[base + local % size]
        keep = (a != b) | (a < 0)
        self_r, self_s = a[keep], b[keep]
        # other near pairs: open the larger cluster end
        r, s = receiver[~same], source[~same]
        rad_r, rad_s = ends.radii(r), ends.radii(s)
        # the same cluster opens for (a, b) and (b, a): ties go to the lower code
        open_r = (r < 0) & ((s >= 0) | (rad_r > rad_s) | ((rad_r == rad_s) & (r < s)))
        w, kid = children(ends, np.where(open_r, r, s))
        new_r = np.where(open_r[w], kid, r[w])
        new_s = np.where(open_r[w], s[w], kid)
        receiver, source = np.r_[self_r, new_r], np.r_[self_s, new_s]
    join = lambda pairs: tuple(np.concatenate([p[k] for p in pairs]) if pairs    # noqa: E731
                               else np.zeros(0, np.int64) for k in (0, 1))
    return join(node_pairs), join(cluster_pairs)
