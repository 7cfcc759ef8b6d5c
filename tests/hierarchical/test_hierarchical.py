"""Hierarchical radiosity (issue 26) on the exact path: physics and bad input. The boxes
here are small enough that every pair of clusters is near, so every link is between
nodes (test_clusters.py tests the links with clusters).

What holds exactly and what only to the discretisation: link factors are exact for the
unoccluded pair, so every node's row of exact factors sums to 1 in a closed box, and the
furnace and the energy balance are exact to the sweeps' tolerance wherever the receivers
of a leaf's links are that leaf (no refinement, or refinement down to the same level
everywhere). Where a coarse node's links are pushed down to finer leaves (intermediate
eps) a leaf gathers its ancestor's area-mean factor, not its own, and both balances hold
only to that constant-basis error (measured, and bounded below).
"""
import dataclasses

import numpy as np
import pytest

import prosim
from prosim import Material
from prosim.errors import SolverError
from prosim.hierarchical import solve
from prosim.hierarchical.links import estimate, initial_pairs, node_patches
from prosim.hierarchical.pushpull import leaf_ranges, pull_matrix, push_matrix
from prosim.patches.hierarchy import Hierarchy
from prosim.testing import unit_cube

GLOW = Material("glow", reflectance=(0.5, 0.5, 0.5), emission=(1.0, 1.0, 1.0))
GREY = Material("grey", reflectance=(0.6, 0.5, 0.4))
LAMP = Material("lamp", reflectance=(0.0, 0.0, 0.0), emission=(5.0, 5.0, 5.0))


def lit_cube(n, inner=None, lamps=1):
    """unit_cube(n, inner) in grey with ``lamps`` ceiling patches near the middle glowing."""
    p = unit_cube(n, inner=inner, material=GREY)
    c = p.centroids
    top = np.flatnonzero(np.isclose(c[:, 2], 1.0) & (np.abs(c[:, 0] - 0.5) < 0.3)
                         & (np.abs(c[:, 1] - 0.5) < 0.3))
    material = np.zeros(p.n, int)
    material[top[:lamps]] = 1
    return dataclasses.replace(p, material=material, materials=(GREY, LAMP))


def balance(result):
    """(3,) absorbed over emitted power, less 1: sum A (1 - rho) H against sum A E."""
    s = result.solution
    areas = s.areas[:, None]
    emitted = (areas * s.patches.emission).sum(axis=0)
    absorbed = (areas * (1 - s.patches.reflectance) * s.irradiance).sum(axis=0)
    return absorbed / emitted - 1


def test_a_closed_boxs_link_rows_sum_to_one():
    """Exact factors: each patch's first links (to every patch it sees) sum to 1."""
    p = unit_cube(2, material=GLOW)
    tree = Hierarchy.of(p)
    links = estimate(tree, node_patches(tree), *initial_pairs(p))
    rows = np.bincount(links.receiver, weights=links.transfer, minlength=p.n)
    assert np.allclose(rows, 1.0, atol=1e-9)
    assert np.all(links.visibility == 1.0)


@pytest.mark.parametrize("eps, min_area", [(1.0, None), (1e-12, 0.1)])
def test_furnace_every_leaf(eps, min_area):
    """B = E / (1 - rho) = 2 at every leaf where every leaf's links start at it: no
    refinement (eps large) or refinement to one level everywhere (eps tiny, min_area)."""
    result = solve(unit_cube(2, material=GLOW), eps=eps, min_area=min_area)
    b = result.solution.radiosity
    assert np.abs(b / 2.0 - 1).max() < 1e-5
    assert np.allclose(result.patch_radiosity, 2.0, rtol=1e-5)
    if min_area is not None:
        assert result.figures["leaves"] == 96          # every patch split once
    assert result.figures["stopped"] == "converged"


@pytest.mark.parametrize("eps, oracle", [(1e-2, "error"), (1e-3, "error"), (1e-3, "bf")])
def test_furnace_every_leaf_when_leaves_receive(eps, oracle):
    """Links moved down to the leaves: each leaf gathers with its own exact factors, so
    B = 2 at every leaf for any eps, however unevenly it refined."""
    result = solve(unit_cube(2, material=GLOW), eps=eps, oracle=oracle, receive="leaves")
    assert result.figures["leaves"] > 24
    assert np.abs(result.solution.radiosity / 2.0 - 1).max() < 1e-5


def test_furnace_at_intermediate_eps_holds_in_the_mean():
    """Pushed-down coarse links (receive="nodes"): the leaves' area mean stays within 1 %
    of 2, though a leaf may be several per cent off (its ancestor's mean factor is not its
    own): no more than 30 % here (measured 0.4 % and 18 % at eps 1e-3)."""
    result = solve(unit_cube(2, material=GLOW), eps=1e-3, receive="nodes")
    s = result.solution
    assert result.figures["leaves"] > 96               # it did refine, unevenly
    mean = (s.areas[:, None] * s.radiosity).sum(axis=0) / s.areas.sum()
    assert np.allclose(mean, 2.0, rtol=1e-2)
    assert np.abs(s.radiosity / 2.0 - 1).max() < 0.3


def test_energy_balance_on_a_closed_lit_box():
    """Emitted = absorbed: to the sweeps' tolerance (1e-6, so 1e-5) where no link is
    pushed down (eps 1: patch to patch; eps tiny: leaf to leaf), and within 1 % where
    coarse links are (a coarse source's light reaches its links' receivers with its own
    mean factor, not each of its leaves'; measured 0.3 % at eps 1e-3 with receive="nodes",
    where the errors of the two ends of a link partly cancel, and 1.9 % with "leaves",
    whose receivers are exact and sources not)."""
    p = lit_cube(2)
    assert np.abs(balance(solve(p, eps=1.0))).max() < 1e-5
    assert np.abs(balance(solve(p, eps=1e-12, min_area=0.1))).max() < 1e-5
    assert np.abs(balance(solve(p, eps=1e-3, receive="nodes"))).max() < 1e-2
    assert np.abs(balance(solve(p, eps=1e-3, receive="leaves"))).max() < 3e-2


def test_agrees_with_direct_on_the_uniform_mesh_as_eps_falls():
    """Unoccluded box, one lamp: the patch means approach those of ``direct`` on exact
    (analytic) factors over the uniform mesh of the same leaves, the error falling with
    eps, to the sweeps' tolerance once every link is between leaves; and they are within
    1 % of ``direct`` on the patches themselves."""
    p = lit_cube(2)
    fine = Hierarchy.of(p).uniform(1)
    elements = fine.elements()
    reference = prosim.solve(elements, prosim.form_factors(elements, "analytic"), "direct")
    want = fine.node_values(reference.radiosity)[:p.n]
    errors = []
    for eps in (1e-2, 1e-3, 1e-4, 1e-12):
        got = solve(p, eps=eps, min_area=0.1).patch_radiosity
        errors.append(np.abs(got - want).max() / want.max())
    assert errors[-1] < 1e-5
    assert all(a >= b for a, b in zip(errors, errors[1:])), errors
    assert errors[0] > 10 * errors[-1]
    coarse = prosim.solve(p, prosim.form_factors(p, "analytic"), "direct").radiosity
    assert np.abs(solve(p, eps=1e-3).patch_radiosity - coarse).max() / coarse.max() < 1e-2


def test_an_occluded_box_agrees_with_direct_on_nishita():
    """A cube in a cube lit from four ceiling patches: within 3 % (of the brightest patch)
    of ``direct`` on ``nishita`` factors (measured 0.25 %), and links partly hidden exist."""
    p = lit_cube(4, inner=0.4, lamps=4)
    reference = prosim.solve(p, prosim.form_factors(p, "nishita"), "direct").radiosity
    result = solve(p, eps=1e-3)
    error = np.abs(result.patch_radiosity - reference).max(axis=0) / reference.max(axis=0)
    assert error.max() < 3e-2
    assert np.any((result.links.visibility > 0) & (result.links.visibility < 1))


def test_visibility_is_reciprocal():
    """V_rs = V_sr: the shadow rays of a pair are the same segments both ways."""
    p = lit_cube(4, inner=0.4)
    tree = Hierarchy.of(p)
    i, j = initial_pairs(p)
    links = estimate(tree, node_patches(tree), i, j)
    partial = np.flatnonzero(links.visibility < 1)
    assert len(partial)
    r, s = links.receiver[partial], links.source[partial]
    back = estimate(tree, node_patches(tree), s, r)
    assert len(back) == len(partial)
    assert np.allclose(back.visibility, links.visibility[partial])
    # reciprocity of the factors too: A_r F_rs = A_s F_sr
    assert np.allclose(p.areas[r] * links.factor[partial], p.areas[s] * back.factor)


def test_the_solution_lies_on_the_leaves():
    result = solve(lit_cube(2), eps=1e-3)
    s, tree = result.solution, result.hierarchy
    assert s.patches.n == len(tree.leaves) == result.figures["leaves"]
    assert s.radiosity.shape == (s.patches.n, 3)
    assert np.allclose(tree.node_values(s.radiosity)[:24], result.patch_radiosity)
    for key in ("nodes", "leaves", "links", "rays", "seconds"):
        assert result.figures[key] > 0


def test_max_elements_stops_refinement_and_says_so():
    with pytest.warns(ResourceWarning, match=r"max_elements.*60.*Raise max_elements or eps"):
        result = solve(lit_cube(2), eps=1e-6, max_elements=60)
    assert result.figures["leaves"] <= 60
    assert result.figures["stopped"] == "max_elements"


def test_max_links_stops_refinement_and_says_so():
    """max_links bounds the links the oracle keeps (with receive="leaves" they are then
    moved down to the leaves, which makes more)."""
    with pytest.warns(ResourceWarning, match=r"max_links.*700"):
        result = solve(lit_cube(2), eps=1e-6, max_links=700, receive="nodes")
    assert 480 <= result.figures["links"] <= 700
    assert result.figures["stopped"] == "max_links"


@pytest.mark.parametrize("knob, value", [
    ("eps", 0.0), ("eps", float("nan")), ("eps", 2.0), ("eps", "small"),
    ("min_area", -1.0), ("min_area", float("inf")),
    ("max_elements", 0), ("max_elements", 2.5), ("max_links", 0),
    ("oracle", "psychic"), ("passes", 0), ("tol", 0.0), ("max_steps", 0)])
def test_bad_knobs_are_refused_by_name(knob, value):
    with pytest.raises(SolverError, match=knob):
        solve(unit_cube(1, material=GLOW), **{knob: value})


def test_too_few_elements_for_the_patches_is_refused():
    with pytest.raises(SolverError, match="max_elements"):
        solve(unit_cube(2, material=GLOW), max_elements=10)


def test_leaf_ranges_and_push_pull_operators():
    """Per node, the range of its leaves' radiosities; push (leaf <- ancestors) and pull
    (area means) as the hierarchy says."""
    tree = Hierarchy.of(unit_cube(1, material=GLOW)).uniform(1)
    tree = tree.subdivide(tree.leaves[:1])                   # one leaf deeper
    leaves = tree.leaves
    values = np.arange(len(leaves), dtype=float)[:, None] * np.ones(3)
    ranges = leaf_ranges(tree, values)
    assert np.allclose(ranges[leaves], 0)
    for patch in range(6):
        below = values[tree.patch[leaves] == patch, 0]
        assert ranges[patch] == pytest.approx(below.max() - below.min())
    push = push_matrix(tree)
    assert push.shape == (len(leaves), len(tree.corners))
    assert np.all(np.asarray(push.sum(axis=1)).ravel() == tree.level[leaves] + 1)
    pull = pull_matrix(push, tree.areas()[leaves])
    assert np.allclose(pull @ values, tree.node_values(values))
