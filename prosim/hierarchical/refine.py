"""BF refinement of links (Hanrahan, Salzman & Aupperle 1991), in vectorised rounds.

Each round every link's oracle is evaluated at once; the links over ``threshold`` are
replaced by links from the children of their larger node (split in the hierarchy first
where it is a leaf; a sheet's two sides split together, as :meth:`Hierarchy.subdivide`
does), and the new links are estimated in one batch (:func:`prosim.hierarchical.links.
estimate`). Rounds go on until no link is over, or none of those over has a node larger
than ``min_area``, or the next round would pass ``max_elements`` leaves or ``max_links``
links (then the links that are most over are refined as far as the budget goes, and
refinement stops, saying why).

Links with a cluster (:mod:`.cluster_links`) are refined in the same rounds: one over the
threshold (by :func:`cluster_oracle`) opens its larger end, by radius (a cluster into its
halves or its patches, a node into its quadtree children), unless that end is a node no
larger than ``min_area``; the new pairs that are near are opened at once
(:func:`prosim.hierarchical.cluster_links.open_near`), down to links between nodes.

Oracles, as power in the same units as ``threshold``. They weigh the light a receiver
gathers, not only what it reflects: the light a black receiver (a lamp) absorbs must be
right too, or the energy balance is not (weighing by rho_r, measured on a lit box, left
links into the lamp coarse and lost 2 % of the power; unweighted, 0.3 %):

* ``"bf"``: A_r F_rs V_rs B_s, the light the link carries (BF refinement);
* ``"error"``: A_r (B_s (V_rs spread_rs + F_rs [0 < V_rs < 1]) + F_rs V_rs dB_s),
  a bound on how far the link's light is from what the receiver's leaves would gather
  each from the source's leaves: the factor's spread over the receiver's points, the
  whole link where it is partly hidden (a shadow edge crosses it), and the range dB_s of
  the radiosities of the source's leaves (known from the second pass on; the source's
  mean stands for them all).

Receivers: with ``receive="nodes"`` (Hanrahan et al.) a link stays at the receiver the
oracle chose, and what it gathers is pushed down to the leaves below, each leaf taking its
ancestor's area-mean factor; with ``receive="leaves"`` every link whose receiver has been
split is moved down to its children (not by the oracle) until every receiver is a leaf:
sources at every level, elements receive (substructuring, Cohen et al. 1986). Then each
leaf's own factors, exact, make its row sum to 1 in a closed scene (the furnace holds at
every leaf for any eps), at the price of more links (each leaf links to a partition of
the whole scene).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..formfactors.visibility import Visibility
from ..patches.hierarchy import Hierarchy
from .cluster_links import ClusterLinks, Ends, children, open_near, operators
from .cluster_links import estimate as estimate_clusters
from .clusters import LEAF_SIZE, Clusters
from .links import Links, estimate, node_patches

ORACLES = ("bf", "error")
RECEIVERS = ("nodes", "leaves")
THIN = 2.0      # a quad this many times longer one way than the other is halved, not quartered


@dataclass(frozen=True)
class Refined:
    """What :func:`refine` gives.

    Attributes
    ----------
    hierarchy : Hierarchy
    links : Links
    node_radiosity : (N, 3) float
        The radiosities given, new nodes taking their parent's.
    rounds : int
    refined : int
        Links replaced.
    stopped : str
        Why refinement stopped: "converged" (no link over the threshold, or none that can
        split), "max_elements" or "max_links".
    cluster_links : ClusterLinks
    """

    hierarchy: Hierarchy
    links: Links
    node_radiosity: np.ndarray
    rounds: int
    refined: int
    stopped: str
    cluster_links: ClusterLinks


def oracle(kind: str, links: Links, areas, radiosity, ranges=None) -> np.ndarray:
    """(k,) float: each link's oracle (see the module docstring).

    Parameters
    ----------
    kind : "bf" or "error"
    areas : (N,) float
    radiosity : (N, 3) float
        Per node.
    ranges : (N,) float, optional
        Per node, max - min of its leaves' radiosities (max band); default none.
    """
    r, s = links.receiver, links.source
    light = areas[r] * radiosity[s].max(axis=1)
    if kind == "bf":
        return light * links.transfer
    partial = (links.visibility > 0) & (links.visibility < 1)
    value = light * (links.visibility * links.spread + links.factor * partial)
    if ranges is not None:
        value += areas[r] * links.transfer * ranges[s]
    return value


def cluster_oracle(kind: str, links: ClusterLinks, ends: Ends, radiosity) -> np.ndarray:
    """(k,) float: each cluster link's oracle. ``"bf"``: the light it carries; ``"error"``:
    that light times ``min(1, ((r_R + r_S) / d)^2 + [V < 1])``, the relative error of the
    centres standing for every member pair (second order in size over distance), or the
    whole light where a shadow crosses the link."""
    emit, gather = operators(links, ends)
    light = (gather.T @ ends.area) * (emit @ radiosity).max(axis=1)
    if kind == "bf":
        return light
    size = (ends.radii(links.receiver) + ends.radii(links.source)) / links.distance
    return light * np.minimum(1.0, size ** 2 + (links.visibility < 1))


def refine(hierarchy: Hierarchy, links: Links, node_radiosity, threshold: float,
           min_area: float, max_elements: int, max_links: int, kind: str = "bf",
           receive: str = "nodes", ranges=None, clusters: Clusters | None = None,
           cluster_links: ClusterLinks | None = None) -> Refined:
    """Refine ``links`` and ``cluster_links`` until no oracle exceeds ``threshold`` (see the
    module docstring).

    Parameters
    ----------
    hierarchy : Hierarchy
    links : Links
    node_radiosity : (N, 3) float
        B per node, for the oracle (emission in the first pass).
    threshold : float
        Power.
    min_area : float
        Nodes no larger than this are not split.
    max_elements, max_links : int
    kind : "bf" or "error"
    receive : "nodes" or "leaves"
        Where links between nodes end (see the module docstring); ``max_links`` is checked
        before links are moved down to leaves.
    ranges : (N,) float, optional
        Per node, the range of its leaves' radiosities (for the ``"error"`` oracle).
    clusters : Clusters, optional
        Needed with ``cluster_links``.
    cluster_links : ClusterLinks, optional
        A cluster link over the threshold opens its larger end (its halves, its patches,
        or a node's children), the other kept.
    """
    vis = Visibility.of(hierarchy.patches)
    radiosity = np.asarray(node_radiosity, dtype=float)
    ranges = None if ranges is None else np.asarray(ranges, dtype=float)
    clinks = ClusterLinks.empty() if cluster_links is None else cluster_links
    rounds = refined = 0
    stopped = "converged"
    while True:
        areas = hierarchy.areas()
        value = oracle(kind, links, areas, radiosity, ranges)
        over = np.flatnonzero(value > threshold)
        r, s = links.receiver[over], links.source[over]
        # split the larger node; the other where the larger is already too small
        split_r = areas[r] >= areas[s]
        node = np.where(split_r, r, s)
        small = areas[node] <= min_area
        split_r = np.where(small, ~split_r, split_r)
        node = np.where(split_r, r, s)
        ok = areas[node] > min_area
        over, split_r, node = over[ok], split_r[ok], node[ok]
        c_over, open_r, c_end, c_value = _cluster_candidates(
            kind, clinks, clusters, hierarchy, radiosity, areas, threshold, min_area)
        if not len(over) and not len(c_over):
            break
        take, stopped = _within_budget(
            hierarchy, len(links) + len(clinks), np.r_[value[over], c_value],
            np.r_[node, np.where(c_end >= 0, c_end, -1)], max_elements, max_links)
        if not len(take):
            break
        mine, theirs = take[take < len(over)], take[take >= len(over)] - len(over)
        over, split_r, node = over[mine], split_r[mine], node[mine]
        c_over, open_r, c_end = c_over[theirs], open_r[theirs], c_end[theirs]
        old = len(hierarchy.corners)
        hierarchy = _split(hierarchy, np.r_[node, c_end[c_end >= 0]])
        radiosity = _inherit(hierarchy, radiosity, old)
        ranges = None if ranges is None else _inherit(hierarchy, ranges, old)
        nodes = node_patches(hierarchy)
        kids = hierarchy.children[node]                                     # (b, 4)
        link, slot = np.nonzero(kids >= 0)
        child = kids[link, slot]
        new_r = [np.where(split_r[link], child, links.receiver[over][link])]
        new_s = [np.where(split_r[link], links.source[over][link], child)]
        keep = np.ones(len(links), bool)
        keep[over] = False
        fresh_clusters = ClusterLinks.empty()
        if len(c_over):
            ends = Ends.of(clusters, hierarchy)
            r, s = clinks.receiver[c_over], clinks.source[c_over]
            w, kid = children(ends, c_end)
            (pair_r, pair_s), far = open_near(ends, np.where(open_r[w], kid, r[w]),
                                              np.where(open_r[w], s[w], kid))
            new_r.append(pair_r)
            new_s.append(pair_s)
            fresh_clusters = estimate_clusters(ends, *far, vis)
            c_keep = np.ones(len(clinks), bool)
            c_keep[c_over] = False
            clinks = ClusterLinks.join([clinks.select(c_keep), fresh_clusters])
        fresh = estimate(hierarchy, nodes, np.concatenate(new_r), np.concatenate(new_s), vis)
        links = Links.join([links.select(keep), fresh])
        if receive == "leaves":
            links = _receive_at_leaves(hierarchy, links, vis)
        rounds += 1
        refined += len(over) + len(c_over)
        if stopped != "converged":
            break
    return Refined(hierarchy, links, radiosity, rounds, refined, stopped, clinks)


def _cluster_candidates(kind, clinks, clusters, hierarchy, radiosity, areas, threshold,
                        min_area):
    """The cluster links over the threshold: (index, open the receiver?, the end to open,
    oracle value). The larger end (by radius) opens, unless it is a node too small to
    split; then the other, a cluster, does."""
    if not len(clinks):
        return np.zeros(0, int), np.zeros(0, bool), np.zeros(0, int), np.zeros(0)
    ends = Ends.of(clusters, hierarchy)
    value = cluster_oracle(kind, clinks, ends, radiosity)
    over = np.flatnonzero(value > threshold)
    r, s = clinks.receiver[over], clinks.source[over]
    open_r = ends.radii(r) >= ends.radii(s)
    end = np.where(open_r, r, s)
    small = (end >= 0) & (areas[np.maximum(end, 0)] <= min_area)
    open_r = np.where(small, ~open_r, open_r)
    return over, open_r, np.where(open_r, r, s), value[over]


def _receive_at_leaves(hierarchy: Hierarchy, links: Links, vis) -> Links:
    """The links with every receiver that has children replaced by its children, down to
    the leaves."""
    nodes = node_patches(hierarchy)
    while True:
        inner = hierarchy.children[links.receiver, 0] >= 0
        if not inner.any():
            return links
        moved = np.flatnonzero(inner)
        kids = hierarchy.children[links.receiver[moved]]
        link, slot = np.nonzero(kids >= 0)
        fresh = estimate(hierarchy, nodes, kids[link, slot], links.source[moved][link], vis)
        links = Links.join([links.select(~inner), fresh])


def _within_budget(hierarchy, n_links, value, node, max_elements, max_links):
    """Which candidates to refine this round (indices into ``value``, those most over
    first) so that leaves and links stay within their budgets, and "converged" or the
    budget that cut them short. ``node`` is the node each splits, -1 where a cluster
    opens (no new leaves; about LEAF_SIZE - 1 new links)."""
    order = np.argsort(-value, kind="stable")
    node = node[order]
    is_node = node >= 0
    safe = np.maximum(node, 0)
    leaf = is_node & (hierarchy.children[safe, 0] < 0)
    # a new split adds up to three leaves (six on a sheet, whose twin splits too)
    sheet = hierarchy.patches.twin[hierarchy.patch[safe]] >= 0
    first = np.zeros(len(node), bool)
    first[np.unique(node, return_index=True)[1]] = True
    new_leaves = np.cumsum(np.where(leaf & first, np.where(sheet, 6, 3), 0))
    kids = np.where(is_node, np.where(leaf, 4, (hierarchy.children[safe] >= 0).sum(axis=1)),
                    LEAF_SIZE)
    new_links = np.cumsum(kids - 1)
    fits = (len(hierarchy.leaves) + new_leaves <= max_elements) & \
        (n_links + new_links <= max_links)
    if fits.all():
        return order, "converged"
    stopped = "max_elements" if len(hierarchy.leaves) + new_leaves[-1] > max_elements \
        else "max_links"
    count = int(np.argmin(fits))          # the first that does not fit (fits only falls)
    return order[:count], stopped


def _split(hierarchy: Hierarchy, node) -> Hierarchy:
    """The hierarchy with the leaves among ``node`` split (long thin quads halved across
    their long axis)."""
    leaves = np.unique(node[hierarchy.children[node, 0] < 0])
    if not len(leaves):
        return hierarchy
    lengths = hierarchy.axis_lengths()[leaves]
    thin = lengths.max(axis=1) > THIN * lengths.min(axis=1)
    quad = hierarchy.corners[leaves, 3] >= 0
    axes = np.where(thin & quad, np.argmax(lengths, axis=1), -1)
    return hierarchy.subdivide(leaves, axes)


def _inherit(hierarchy: Hierarchy, values, old: int):
    """Per-node ``values`` of the first ``old`` nodes, extended to the new ones (each its
    parent's: one split per round, so every parent is an old node)."""
    return np.concatenate([values, values[hierarchy.parent[old:]]])
