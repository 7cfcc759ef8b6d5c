"""Clusters: a bounding-volume hierarchy over the patches (Smits, Arvo & Greenberg 1994).

Hierarchical radiosity without clusters starts from a link between every pair of patches
(n^2 of them). Clusters are nodes above the patches: cluster 0 holds every patch, and each
cluster is halved at the median of its patches' centroids along its longest side, down to
clusters of at most ``LEAF_SIZE`` patches, whose children are those patches. The first link
is the root cluster with itself; refinement opens clusters only where the light, or their
nearness, asks for it.

A cluster is a range of one ordering of the patches (``order[lo:hi]``), so its members
are contiguous, and it is built level by level, each level in one vectorised sort.

Ends of links are written as one integer: ``e >= 0`` is node ``e`` of the patches'
quadtrees (:class:`prosim.patches.Hierarchy`), ``e < 0`` is cluster ``~e``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..formfactors.sampling import map_square
from ..records import Patches

LEAF_SIZE = 4            # patches in a cluster that is not halved again
SAMPLES = 16             # sample points per cluster
GOLDEN = (np.sqrt(5) - 1) / 2


@dataclass(frozen=True)
class Clusters:
    """A bounding-volume hierarchy of clusters over the patches.

    Attributes
    ----------
    order : (n,) int
        The patches, each cluster's members contiguous.
    lo, hi : (C,) int
        Cluster c holds ``order[lo[c]:hi[c]]``; cluster 0 holds all.
    children : (C, 2) int
        The two halves of each cluster, -1 -1 for a cluster whose children are its patches.
    center : (C, 3) float
        The middle of the bounding box of the members' vertices.
    radius : (C,) float
        Half the box's diagonal: every member lies within it of ``center``.
    area : (C,) float
        The members' total area.
    points, normals : (C, SAMPLES, 3) float
        Sample points on the members, stratified by area, with their patch's normal: the
        ends of shadow rays and the nodes of the kernel's rule.
    weights : (C, SAMPLES) float
        The share of the members' area each point stands for.
    """

    order: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    children: np.ndarray
    center: np.ndarray
    radius: np.ndarray
    area: np.ndarray
    points: np.ndarray
    normals: np.ndarray
    weights: np.ndarray

    def __len__(self) -> int:
        return len(self.lo)

    @classmethod
    def of(cls, patches: Patches, leaf_size: int = LEAF_SIZE) -> "Clusters":
        """The median-split hierarchy of ``patches``' centroids."""
        n = patches.n
        order = np.arange(n)
        lo, hi, children = [0], [n], []
        frontier = np.array([0])
        while len(frontier):
            los, his = np.array(lo)[frontier], np.array(hi)[frontier]
            split = his - los > leaf_size
            frontier, los, his = frontier[split], los[split], his[split]
            if not len(frontier):
                break
            sizes = his - los
            label = np.repeat(np.arange(len(frontier)), sizes)
            place = spans(los, sizes)
            xyz = patches.centroids[order[place]]
            low = np.minimum.reduceat(xyz, np.r_[0, np.cumsum(sizes)[:-1]], axis=0)
            high = np.maximum.reduceat(xyz, np.r_[0, np.cumsum(sizes)[:-1]], axis=0)
            axis = np.argmax(high - low, axis=1)
            key = xyz[np.arange(len(place)), axis[label]]
            order[place] = order[place][np.lexsort((key, label))]
            mid = (los + his) // 2
            first = len(lo)
            lo.extend(np.column_stack([los, mid]).ravel().tolist())
            hi.extend(np.column_stack([mid, his]).ravel().tolist())
            children.append((frontier, first + 2 * np.arange(len(frontier))))
            frontier = np.arange(first, len(lo))
        lo, hi = np.array(lo), np.array(hi)
        kids = np.full((len(lo), 2), -1)
        parent = np.full(len(lo), -1)
        for nodes, first in children:
            kids[nodes] = np.column_stack([first, first + 1])
            parent[first], parent[first + 1] = nodes, nodes
        center, radius = _spheres(patches, order, lo, hi, kids, parent)
        running = np.r_[0.0, np.cumsum(patches.areas[order])]
        area = running[hi] - running[lo]
        points, normals, weights = _samples(patches, order, lo, hi, area, running)
        return cls(order, lo, hi, kids, center, radius, area, points, normals, weights)

    def members(self, cluster) -> tuple[np.ndarray, np.ndarray]:
        """For clusters ``cluster`` (b,), every member patch: (which, patch), which indexing
        ``cluster``."""
        cluster = np.asarray(cluster, dtype=np.int64)
        sizes = self.hi[cluster] - self.lo[cluster]
        which = np.repeat(np.arange(len(cluster)), sizes)
        return which, self.order[spans(self.lo[cluster], sizes)]


def spans(starts, sizes) -> np.ndarray:
    """The integers start .. start + size - 1 of every range, one after another."""
    sizes = np.asarray(sizes, dtype=np.int64)
    total = int(sizes.sum())
    if not total:
        return np.zeros(0, np.int64)
    offsets = np.repeat(np.asarray(starts, dtype=np.int64) - np.r_[0, np.cumsum(sizes)[:-1]],
                        sizes)
    return offsets + np.arange(total)


def _spheres(patches, order, lo, hi, kids, parent):
    """(C, 3) centres and (C,) radii of the clusters' boxes, from the leaves up."""
    corners = patches.corners
    points = patches.vertices[np.maximum(corners, 0)]                  # (n, 4, 3)
    points = np.where((corners >= 0)[..., None], points, points[:, :1])
    low, high = points.min(axis=1)[order], points.max(axis=1)[order]
    box_low = np.full((len(lo), 3), np.inf)
    box_high = np.full((len(lo), 3), -np.inf)
    leaf = np.flatnonzero(kids[:, 0] < 0)
    leaf = leaf[np.argsort(lo[leaf])]                 # leaves partition 0 .. n in order
    box_low[leaf] = np.minimum.reduceat(low, lo[leaf], axis=0)
    box_high[leaf] = np.maximum.reduceat(high, lo[leaf], axis=0)
    depth = np.zeros(len(lo), int)
    for c in range(1, len(lo)):                       # parents come before children
        depth[c] = depth[parent[c]] + 1
    for d in range(depth.max(), 0, -1):
        at = np.flatnonzero(depth == d)
        np.minimum.at(box_low, parent[at], box_low[at])
        np.maximum.at(box_high, parent[at], box_high[at])
    return (box_low + box_high) / 2, np.linalg.norm(box_high - box_low, axis=1) / 2


def _samples(patches, order, lo, hi, area, running):
    """SAMPLES points per cluster, stratified by area: the k-th falls at area share
    (k + 1/2) / SAMPLES of its members, in that patch; the c samples that fall in one patch
    are a golden-ratio lattice of its parameter square, ((i + 1/2) / c, frac((i + 1/2)
    phi)) for i < c, or its centroid where c = 1. Each point's weight is its patch's area
    over c, normalised."""
    q = SAMPLES
    share = (np.arange(q) + 0.5) / q
    target = running[lo][:, None] + share[None, :] * area[:, None]         # (C, q)
    at = np.clip(np.searchsorted(running, target, side="right") - 1, lo[:, None],
                 hi[:, None] - 1)                                          # sorted per row
    start = np.ones(at.shape, bool)
    start[:, 1:] = at[:, 1:] != at[:, :-1]
    run = np.cumsum(start.ravel()) - 1                                     # one id per run
    first = np.flatnonzero(start.ravel())
    rank = np.arange(at.size) - first[run]
    count = np.bincount(run)[run]
    u = np.where(count > 1, (rank + 0.5) / count, 0.5)
    v = np.where(count > 1, ((rank + 0.5) * GOLDEN) % 1.0, 0.5)
    rows = order[at.ravel()]
    triangle = ~patches.is_quad[rows] & (count == 1)
    u = np.where(triangle, 2 / 3, u)                  # the centroid of the collapsed square
    points = map_square(patches, rows, u[:, None], v[:, None])[0][:, 0]
    weights = (patches.areas[rows] / count).reshape(len(lo), q)
    weights /= weights.sum(axis=1, keepdims=True)
    return (points.reshape(len(lo), q, 3), patches.normals[rows].reshape(len(lo), q, 3),
            weights)
