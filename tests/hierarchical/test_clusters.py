"""Clustering in hierarchical radiosity (issue 26): the volume hierarchy, links with
clusters, and what the solve gives with them.

Links with clusters are approximate (a rank-one kernel scaled to a 16 x 16 rule of the
kernel, see :mod:`prosim.hierarchical.cluster_links`), so where the tests of the exact
path (test_hierarchical.py, whose boxes are too small for any cluster link) hold to the
sweeps' tolerance, these hold to the approximation's measured error, with the measured
figure in each docstring. What stays exact: reciprocity member pair by member pair, the
furnace in the mean, and agreement with the unclustered solve as eps falls.
"""
import dataclasses

import numpy as np
import pytest

from prosim import Material
from prosim.formfactors.analytic import unoccluded_exchange
from prosim.formfactors.visibility import Visibility
from prosim.hierarchical import solve
from prosim.hierarchical.cluster_links import Ends, open_near, operators
from prosim.hierarchical.clusters import LEAF_SIZE, SAMPLES, Clusters
from prosim.hierarchical.links import node_patches
from prosim.patches.hierarchy import Hierarchy
from prosim.testing import unit_cube

from .test_hierarchical import GLOW, balance, lit_cube


def first_links(patches):
    """The root cluster with itself opened where near: (hierarchy, ends, node pairs,
    cluster links)."""
    from prosim.hierarchical.cluster_links import estimate
    tree = Hierarchy.of(patches)
    ends = Ends.of(Clusters.of(patches), tree)
    root = np.array([~0])
    node_pairs, cluster_pairs = open_near(ends, root, root)
    return tree, ends, node_pairs, estimate(ends, *cluster_pairs, Visibility.of(patches))


def test_the_volume_hierarchy_partitions_the_patches():
    p = unit_cube(6)
    c = Clusters.of(p)
    assert sorted(c.order) == list(range(p.n))
    assert (c.lo[0], c.hi[0]) == (0, p.n)
    inner = c.children[:, 0] >= 0
    kids = c.children[inner]
    assert np.all(c.lo[kids[:, 0]] == c.lo[inner]) and np.all(c.hi[kids[:, 1]] == c.hi[inner])
    assert np.all(c.hi[kids[:, 0]] == c.lo[kids[:, 1]])
    assert (c.hi - c.lo)[~inner].max() <= LEAF_SIZE
    which, patch = c.members(np.arange(len(c)))
    corners = p.vertices[p.corners[patch]]
    reach = np.linalg.norm(corners - c.center[which][:, None], axis=2).max(axis=1)
    assert np.all(reach <= c.radius[which] * (1 + 1e-12))
    assert np.allclose(np.bincount(which, p.areas[patch]), c.area)
    assert c.points.shape == (len(c), SAMPLES, 3)
    assert np.allclose(c.weights.sum(axis=1), 1.0)


def test_cluster_links_are_reciprocal_member_by_member():
    """A_i T_ij = A_j T_ji for the member-level transfer T = gather @ emit of the first
    cluster links, which come in both directions."""
    p = unit_cube(6, material=GLOW)
    tree, ends, _, links = first_links(p)
    assert len(links) > 100
    pairs = set(zip(links.receiver.tolist(), links.source.tolist()))
    assert all((s, r) in pairs for r, s in pairs)
    emit, gather = operators(links, ends)
    transfer = (gather @ emit).toarray()
    assert transfer.max() > 0
    flow = p.areas[:, None] * transfer
    assert np.allclose(flow, flow.T, rtol=1e-9, atol=1e-15)


def test_members_own_shadow_rays_keep_reciprocity_and_travel_with_their_links():
    """With a block inside, members see the other end partly (their own rays, 0 < v < 1
    for some) and the member-level transfer is still reciprocal; selecting links carries
    each member's visibility along (the operators of a selection are the selected rows
    and columns of the whole)."""
    p = unit_cube(6, inner=0.4, material=GLOW)
    tree, ends, _, links = first_links(p)
    assert np.any((links.seen_r > 0) & (links.seen_r < 1))
    assert len(links.seen_r) == links.members_r.sum()
    assert len(links.seen_s) == links.members_s.sum()
    emit, gather = operators(links, ends)
    flow = p.areas[:, None] * (gather @ emit).toarray()
    assert np.allclose(flow, flow.T, rtol=1e-9, atol=1e-15)
    keep = np.arange(len(links)) % 3 == 1
    part_emit, part_gather = operators(links.select(keep), ends)
    assert np.allclose(part_emit.toarray(), emit.toarray()[keep])
    assert np.allclose(part_gather.toarray(), gather.toarray()[:, keep])
    again = type(links).join([links.select(~keep), links.select(keep)])
    assert np.allclose(np.sort(operators(again, ends)[0].toarray().sum(axis=1)),
                       np.sort(emit.toarray().sum(axis=1)))


def test_cluster_links_carry_the_exchange_of_their_members():
    """Each first cluster link's power for unit radiosities against the exact sum of its
    member pairs' unoccluded exchanges (an open cube: nothing occludes): within 15 % per
    link and 1 % in the mean (measured 9.7 % and 0.05 %); the centres alone would be 50 %
    and 9 % off."""
    p = unit_cube(6, material=GLOW)
    tree, ends, _, links = first_links(p)
    emit, gather = operators(links, ends)
    got = (gather.T @ ends.area) * (emit @ np.ones(len(tree.corners)))
    nodes = node_patches(tree)
    w_r, m_r = ends.members(links.receiver)
    w_s, m_s = ends.members(links.source)
    # every member pair of every link, in one batch
    link, i, j = [], [], []
    for k in range(len(links)):
        a, b = np.meshgrid(m_r[w_r == k], m_s[w_s == k], indexing="ij")
        link.append(np.full(a.size, k))
        i.append(a.ravel())
        j.append(b.ravel())
    pair = unoccluded_exchange(nodes, np.concatenate(i), np.concatenate(j))[0]
    exact = np.bincount(np.concatenate(link), pair, minlength=len(links))
    error = got / exact - 1
    assert np.all(links.visibility == 1.0)
    assert np.abs(error).max() < 0.15
    assert abs(np.average(error, weights=exact)) < 1e-2


def test_clusters_remove_the_n_squared_start():
    """The first links number far fewer than n^2 (a near field and a far field), and the
    solve agrees with the unclustered one (which starts from all n^2 pairs)."""
    p = lit_cube(8, inner=0.3)
    _, _, node_pairs, links = first_links(p)
    assert len(node_pairs[0]) + len(links) < 0.5 * p.n ** 2
    clustered, whole = solve(p, eps=1e-3), solve(p, eps=1e-3, clusters=False)
    assert clustered.figures["clusters"] > 0 and clustered.figures["cluster_links"] > 0
    assert whole.figures["clusters"] == whole.figures["cluster_links"] == 0
    assert clustered.figures["links"] < 0.5 * whole.figures["links"]
    gap = np.abs(clustered.patch_radiosity - whole.patch_radiosity).max()
    assert gap / whole.patch_radiosity.max() < 5e-3          # measured 0.07 %


@pytest.mark.parametrize("receive", ["nodes", "leaves"])
def test_energy_balance_with_clusters_within_one_and_a_half_percent(receive):
    """A lit box with a block inside: absorbed against emitted within 1.5 % from eps 1e-2
    to 1e-4 either way links are received (measured 1.0 % at most here). It does not fall
    to 0 with eps: a cluster link is refined only where its light, times its error bound,
    is over eps times the power, and the many small ones left carry their rules' and rays'
    error. Measured over 12 boxes (8, 6 and 10 patches a side, blocks of 0.3, 0.4 and
    0.25, two lamps, eps 3e-2 to 1e-3): 1.1 % in the mean, 1.7 % at most, where one
    visibility per cluster link (before each member cast its own rays) gave 1.5 % and 2.4 %
    (and 0.64 % on this box, by luck: the bound here was 1 % then)."""
    p = lit_cube(8, inner=0.3)
    for eps in (1e-2, 1e-4):
        assert np.abs(balance(solve(p, eps=eps, receive=receive))).max() < 1.5e-2, eps


def test_furnace_with_clusters():
    """A glowing closed cube (B = 2 everywhere): the leaves' area mean within 0.5 % for
    any eps; with no refinement (eps 1) every leaf within 4 % (measured 2.9 %: the cluster
    links' own error)."""
    p = unit_cube(8, material=GLOW)
    for eps in (1.0, 1e-3):
        s = solve(p, eps=eps).solution
        mean = s.areas @ s.radiosity / s.areas.sum()
        assert np.allclose(mean, 2.0, rtol=5e-3), (eps, mean)
    s = solve(p, eps=1.0).solution
    assert np.abs(s.radiosity / 2 - 1).max() < 4e-2


def test_emitters_reached_only_through_clusters():
    """A small lamp far from a floor of many patches, nothing else: the floor is lit
    through cluster links alone at eps 1 (no refinement), and matches the closed form of
    a small source, E A cos cos / (pi d^2) rho, within 2 % at the floor's middle
    (measured 1.2 %)."""
    floor = unit_cube(16, material=Material("floor", reflectance=(0.5, 0.5, 0.5)))
    bottom = np.flatnonzero(np.isclose(floor.centroids[:, 2], 0.0))
    keep = np.zeros(floor.n, bool)
    keep[bottom] = True
    lamp = Material("lamp", reflectance=(0.0, 0.0, 0.0), emission=(1.0, 1.0, 1.0))
    s = 0.01                                        # a 1 cm lamp 3 m above, facing down
    vertices = np.vstack([floor.vertices, [[0.5 - s, 0.5 - s, 3.0], [0.5 + s, 0.5 - s, 3.0],
                                           [0.5 + s, 0.5 + s, 3.0], [0.5 - s, 0.5 + s, 3.0]]])
    v0 = len(floor.vertices)
    corners = np.vstack([floor.corners[keep], [[v0, v0 + 3, v0 + 2, v0 + 1]]])
    material = np.r_[np.zeros(keep.sum(), int), 1]
    from prosim.records import Patches
    p = Patches.from_corners(vertices, corners, material, (floor.materials[0], lamp))
    assert np.allclose(p.normals[-1], [0, 0, -1])
    result = solve(p, eps=1.0)
    assert result.figures["cluster_links"] > 0
    middle = np.argmin(np.linalg.norm(p.centroids[:-1] - [0.5, 0.5, 0.0], axis=1))
    want = 0.5 * 1.0 * (2 * s) ** 2 / (np.pi * 3.0 ** 2)
    got = result.patch_radiosity[middle, 0]
    assert got == pytest.approx(want, rel=2e-2)


def test_a_patch_a_million_times_larger_than_another():
    """A 0.1 x 0.1 mm patch on a wall patch of 17 x 17 cm (2.8 million times its area) in a
    1 m box: the solve runs, the tiny patch's radiosity is that of its neighbours' light
    (within 5 % of the wall it sits on; measured 2.1 %), and energy balances (0.2 %)."""
    p = lit_cube(6)
    wall = np.flatnonzero(np.isclose(p.centroids[:, 0], 0.0))[0]
    c = p.centroids[wall]
    s = 5e-5
    v0 = len(p.vertices)
    vertices = np.vstack([p.vertices, c + [[1e-6, -s, -s], [1e-6, s, -s], [1e-6, s, s],
                                           [1e-6, -s, s]]])
    corners = np.vstack([p.corners, [[v0, v0 + 1, v0 + 2, v0 + 3]]])
    from prosim.records import Patches
    tiny = Patches.from_corners(vertices, corners, np.r_[p.material, 0], p.materials)
    assert np.allclose(tiny.normals[-1], tiny.normals[wall])
    assert tiny.areas[wall] / tiny.areas[-1] > 1e6
    result = solve(tiny, eps=1e-3)
    b = result.patch_radiosity
    assert b[-1, 0] == pytest.approx(b[wall, 0], rel=5e-2)
    assert np.abs(balance(result)).max() < 2e-2


def test_eps_too_large_is_a_clear_result():
    """eps 1: no link refines; the result is a full solution, not an error."""
    result = solve(lit_cube(8), eps=1.0)
    assert result.figures["leaves"] == result.figures["nodes"] == lit_cube(8).n
    assert result.figures["rounds"] == 0
    assert result.solution.converged
    assert np.all(np.isfinite(result.solution.radiosity))


def test_clusters_knob_is_a_flag():
    from prosim.errors import SolverError
    with pytest.raises(SolverError, match="clusters"):
        solve(unit_cube(1, material=GLOW), clusters="yes")


def test_lit_cube_is_unchanged_by_clusters_flag_where_every_cluster_is_near():
    """In a 2 x 2 x 2 box every cluster pair is near and opens to patches: the clustered
    solve is the unclustered one."""
    p = lit_cube(2)
    a, b = solve(p, eps=1e-3), solve(p, eps=1e-3, clusters=False)
    assert a.figures["cluster_links"] == 0
    assert np.allclose(a.solution.radiosity, b.solution.radiosity)
    assert dataclasses.asdict(a.links) is not None
