"""The patch / element hierarchy and substructuring (Cohen et al. 1986)."""
import numpy as np
import pytest

import prosim
from prosim.adaptive import substructure
from prosim.errors import MeshError
from prosim.formfactors import get_method
from prosim.formfactors.elements import element_factors
from prosim.patches.hierarchy import Hierarchy


@pytest.fixture(scope="module")
def pyramid():
    return prosim.make_patches(prosim.load_scene("hollow_pyramid"), max_edge=0.8)


def test_subdivision_conserves_area_material_and_closure(pyramid):
    tree = Hierarchy.of(pyramid).uniform(1)
    some = tree.leaves[::7]
    tree = tree.subdivide(some)
    elements = tree.elements()
    patch = tree.patch[tree.leaves]
    # every patch's elements cover it exactly, in its material, region and plane
    assert np.allclose(np.bincount(patch, weights=elements.areas, minlength=pyramid.n),
                       pyramid.areas, rtol=1e-12)
    assert np.array_equal(elements.material, pyramid.material[patch])
    assert np.array_equal(elements.region, pyramid.region[patch])
    assert np.allclose(elements.normals, pyramid.normals[patch], atol=1e-12)
    assert elements.camera == pyramid.camera              # renders take the scene's view
    # the sides of the sheet split together and stay paired
    sides = elements.twin >= 0
    assert sides.sum() == (pyramid.twin[patch] >= 0).sum()
    assert np.array_equal(patch[elements.twin[sides]], pyramid.twin[patch[sides]])
    assert np.allclose(elements.centroids[elements.twin[sides]], elements.centroids[sides])
    # a uniform split keeps the mesh conforming (midpoints shared): closed
    assert Hierarchy.of(pyramid).uniform(2).elements().is_closed
    with pytest.raises(MeshError, match="already split"):
        tree.subdivide([0])


def test_a_node_is_the_area_weighted_mean_of_its_children(pyramid):
    tree = Hierarchy.of(pyramid).uniform(1)
    tree = tree.subdivide(tree.leaves[:5])
    values = np.random.default_rng(1).uniform(0, 1, (len(tree.leaves), 3))
    nodes = tree.node_values(values)
    areas = tree.areas()
    for node in np.flatnonzero(tree.children[:, 0] >= 0):
        kids = tree.children[node]
        assert np.allclose(nodes[node], areas[kids] @ nodes[kids] / areas[kids].sum())
    assert np.allclose(areas[:pyramid.n] @ nodes[:pyramid.n],
                       tree.elements().areas @ values)             # power is conserved


def test_substructuring_in_a_furnace_and_its_consistency():
    furnace = prosim.make_patches(prosim.load_scene("furnace"), max_edge=0.5)
    result = substructure(Hierarchy.of(furnace).uniform(1), "analytic")
    assert np.allclose(result.element_solution.radiosity, 1 / (1 - 0.5), rtol=1e-9)
    # the patches' radiosity is the area mean of their elements' (exactly, by construction)
    pyramid = prosim.make_patches(prosim.load_scene("hollow_pyramid"), max_edge=0.8)
    tree = Hierarchy.of(pyramid).uniform(1)
    result = substructure(tree, get_method("hemicube", resolution=16))
    mean = tree.node_values(result.element_solution.radiosity)[:pyramid.n]
    assert np.allclose(mean, result.patch_solution.radiosity, rtol=1e-10)
    walls = result.element_solution.patches.material == \
        [m.name for m in pyramid.materials].index("walls")
    assert result.element_solution.radiosity[walls].min() > 0       # through the sheet, as before
    # element factors to whole patches do not depend on how the receivers are cut
    finer = tree.subdivide(tree.leaves[tree.patch[tree.leaves] != 0])
    analytic = get_method("analytic")
    first = element_factors(tree, analytic, rows=np.arange(4))
    again = element_factors(finer, analytic, rows=np.arange(4))
    assert np.allclose(first, again, rtol=1e-6, atol=1e-9)


def test_refining_splits_where_the_light_changes_and_nowhere_else():
    from prosim.adaptive import contrast, refine

    furnace = prosim.make_patches(prosim.load_scene("furnace"), max_edge=0.5)
    # uniform light: nothing to split (one round, no element added)
    assert refine(furnace, "hemicube", threshold=1e-3).rounds == ((furnace.n, 0),)
    room = prosim.make_patches(prosim.load_scene("cube_in_cube"), max_edge=0.7)
    method = get_method("hemicube", resolution=16)
    refined = refine(room, method, threshold=0.1, max_depth=2)
    tree = refined.hierarchy
    counts, splits = np.array(refined.rounds).T
    assert splits[-1] == 0 and counts[-1] > room.n and tree.depths().max() <= 2
    # the elements left whole that max_depth would let split (in four, or halved as the
    # loop would halve them) are those across which the light hardly changes
    from prosim.adaptive import split_axes
    final = refined.result.element_solution
    from prosim.photometry import KEY, auto_exposure
    white = KEY / auto_exposure(final.patches, final.radiosity)
    step = np.where(split_axes(tree, final.radiosity, white) < 0, 1.0, 0.5)
    coarse = tree.depths()[tree.leaves] + step <= 2
    assert coarse.sum() > room.n / 2
    assert contrast(final.patches, final.radiosity, white)[coarse].max() <= 0.1
    # the budget holds
    small = refine(room, method, threshold=0.01, max_depth=3, budget=600)
    assert len(small.hierarchy.leaves) <= 600 + 3 * 4
    with pytest.raises(ValueError, match="threshold"):
        refine(room, method, threshold=0)


def _edge_value(points, values, ring, x):
    """The value linear along the edge of polygon ``ring`` (point indices) that holds x,
    or None."""
    ring = [k for k in ring if k >= 0]
    for a, b in zip(ring, ring[1:] + ring[:1]):
        pa, pb = points[a], points[b]
        t = (x - pa) @ (pb - pa) / ((pb - pa) @ (pb - pa))
        if -1e-12 <= t <= 1 + 1e-12 and np.linalg.norm(pa + t * (pb - pa) - x) < 1e-9:
            return (1 - t) * values[a] + t * values[b]
    return None


def test_gouraud_is_continuous_where_split_elements_meet_whole_ones():
    from prosim.patches.smoothing import vertex_radiosity

    furnace = prosim.make_patches(prosim.load_scene("furnace"), max_edge=0.5)
    tree = Hierarchy.of(furnace).uniform(1)
    tree = tree.subdivide(tree.children[0])       # patch 0 twice split, its neighbours whole
    elements = tree.elements()
    values = np.random.default_rng(2).uniform(0, 1, (elements.n, 3))
    points, corners, vertex_values = vertex_radiosity(elements, values)
    leaves = tree.leaves
    fine = np.flatnonzero(tree.patch[leaves] == 0)
    whole = np.flatnonzero((tree.patch[leaves] != 0) &
                           (elements.region == furnace.region[0]))
    checked = 0
    for w in whole:
        ring = [k for k in corners[w] if k >= 0]
        for a, b in zip(ring, ring[1:] + ring[:1]):
            for s in np.linspace(0, 1, 9)[1:-1]:
                x = (1 - s) * points[a] + s * points[b]
                outside = (1 - s) * vertex_values[a] + s * vertex_values[b]
                for f in fine:
                    inside = _edge_value(points, vertex_values, list(corners[f]), x)
                    if inside is not None:
                        assert np.allclose(inside, outside, rtol=1e-12), (w, f, s)
                        checked += 1
                        break
    assert checked >= 2 * 7                       # two whole neighbours share an edge with it


def test_locate_finds_the_element_that_holds_each_finer_one(pyramid):
    coarse = Hierarchy.of(pyramid).uniform(1)
    coarse = coarse.subdivide(coarse.leaves[::4])
    finer = Hierarchy.of(pyramid).uniform(3)
    owner = coarse.locate(finer)
    # the finer elements held by each element cover it exactly, in its patch
    assert np.allclose(np.bincount(owner, weights=finer.elements().areas,
                                   minlength=len(coarse.leaves)),
                       coarse.elements().areas, rtol=1e-9)
    assert np.array_equal(coarse.patch[coarse.leaves][owner], finer.patch[finer.leaves])
    edges = Hierarchy.of(pyramid).until(0.1).longest_edges()
    assert edges.max() > 0.1 and edges[Hierarchy.of(pyramid).until(0.1).leaves].max() <= 0.1
    with pytest.raises(MeshError, match="split where"):
        finer.locate(coarse)


@pytest.mark.parametrize("criterion, thresholds", [("max", (0.4, 0.1, 0.02, 1e-9)),
                                                   ("rms", (1e-2, 3e-3, 1e-3, 1e-12))])
def test_adaptive_results_converge_to_the_uniform_reference_as_the_threshold_falls(
        criterion, thresholds):
    from prosim.adaptive import mesh_error, refine

    room = prosim.make_patches(prosim.load_scene("cube_in_cube"), max_edge=0.7)
    method = get_method("hemicube", resolution=16)
    fine = 0.2
    reference = Hierarchy.of(room).until(fine)
    exact = substructure(reference, method).element_solution.radiosity
    errors, counts = [], []
    for threshold in thresholds:
        refined = refine(room, method, threshold=threshold, max_depth=64, min_edge=fine,
                         criterion=criterion)
        errors.append(mesh_error(refined.hierarchy, refined.result.element_solution.radiosity,
                                 reference, exact))
        counts.append(len(refined.hierarchy.leaves))
    rms, top = np.array(errors).T
    assert np.all(np.diff(rms) <= 1e-12) and np.all(np.diff(counts) >= 0)
    assert rms[2] < 0.5 * rms[0]
    # with no threshold left, the mesh is the reference's wherever a picture could show a
    # difference, and so is the light, but for the hemicube's ties (a ray through an edge
    # hits either side: the trees order them apart)
    from prosim.photometry import KEY, auto_exposure
    white = KEY / auto_exposure(reference.elements(), exact)
    shown = mesh_error(refined.hierarchy, refined.result.element_solution.radiosity, reference,
                       exact, clip=white)
    if criterion == "max":
        assert counts[-1] == len(reference.leaves) and rms[-1] < 1e-4 and top[-1] < 2e-3
        assert shown[0] < 1e-4 and shown[1] < 2e-3
    else:
        # rms leaves whole only what shows as white all over (the reference's light there
        # is at or above white everywhere)...
        from prosim.photometry import LUMINANCE
        owner = refined.hierarchy.locate(reference)
        whole = np.flatnonzero(np.bincount(owner) > 1)
        assert counts[-1] <= len(reference.leaves)
        assert np.all(exact[np.isin(owner, whole)] @ LUMINANCE >= white)
        # ...and those shoot as a whole, not as their children's mean: the patches' light
        # moves by that little, everywhere (cube_in_cube: 1.4e-4 of white, RMS, where one
        # element was left whole by four-way splits; halving it split it all the way)
        assert shown[0] < 3e-4 and shown[1] < 2e-3


def test_element_factors_are_exact_where_a_patch_is_in_plain_view():
    from prosim.formfactors.closed_forms import element_to_rectangle
    from prosim.testing import unit_cube

    cube = unit_cube(2)                                  # 0.5 x 0.5 patches
    tree = Hierarchy.of(cube).uniform(1)
    elements = tree.elements()
    at = np.flatnonzero(np.linalg.norm(elements.centroids - [0.125, 0.125, 0], axis=1) < 1e-9)
    above = np.flatnonzero(np.linalg.norm(cube.centroids - [0.25, 0.25, 1], axis=1) < 1e-9)
    method = get_method("hemicube", resolution=4)                 # a coarse one: it aliases
    plain = element_factors(tree, method, rows=at, exact_where_visible=False)[0]
    exact = element_factors(tree, method, rows=at)[0]
    # the patch overhead is four rectangles with a corner over the element's centre
    closed = sum(element_to_rectangle(a, b, 1) for a in (0.125, 0.375) for b in (0.125, 0.375))
    assert exact[above[0]] == pytest.approx(closed, rel=1e-9)
    assert abs(plain[above[0]] - closed) > 1e-4          # what the hemicube alone gives
    assert exact.sum() == pytest.approx(plain.sum(), rel=1e-12) == 1.0   # no light lost
    # as an area mean over the element (a 4 x 4 Gauss rule): the element-to-patch factor,
    # against the closed form of parallel rectangles, and the centre's is a point value
    from prosim.formfactors.closed_forms import rectilinear_polygons
    mean = element_factors(tree, method, rows=at, exact_order=4)[0]
    closed_mean = rectilinear_polygons(elements.polygons(at)[0],
                                       cube.polygons(above)[0]) / elements.areas[at[0]]
    assert mean[above[0]] == pytest.approx(closed_mean, rel=1e-4)
    assert abs(exact[above[0]] - closed_mean) > 1e-3 * closed_mean
    assert mean.sum() == pytest.approx(1.0, rel=1e-12)


def test_the_far_field_bound_holds_and_skipping_by_it_changes_no_factor():
    """F from a point to a polygon of area A whose nearest point is d away is at most
    A / (pi d^2): ``_exact_where_visible`` computes no exact factor where that (or facing
    away) says it cannot be chosen. Checked against Lambert's formula on every pair."""
    from prosim.formfactors.elements import _circumradii, _exact_where_visible
    from prosim.formfactors.polygons import point_to_polygon

    patches = prosim.make_patches(prosim.load_scene("cornell_box"), max_edge=0.35)
    tree = Hierarchy.of(patches).uniform(1)
    elements = tree.elements()
    rng = np.random.default_rng(3)
    block = rng.choice(elements.n, 40, replace=False)
    r, j = np.repeat(block, patches.n), np.tile(np.arange(patches.n), len(block))
    exact = point_to_polygon(elements.centroids[r], elements.normals[r], patches.polygons(j))
    d = np.maximum(np.linalg.norm(elements.centroids[r] - patches.centroids[j], axis=1)
                   - _circumradii(patches)[j], 0.0)
    far = d > 0
    assert np.all(exact[far] <= patches.areas[j][far] / (np.pi * d[far] ** 2))
    assert (far & (exact > 0)).sum() > 1000                  # the bound was put to work

    rows = element_factors(tree, get_method("hemicube", resolution=8), rows=block,
                           exact_where_visible=False)
    pruned = _exact_where_visible(patches, elements, block, rows.copy())
    # the same pass with every pair computed: the rule it applies, written out
    from prosim.formfactors.hybrid import visible_fraction
    b = np.arange(len(block)).repeat(patches.n)
    emits = patches.emission.max(axis=1) > 0
    chosen = (exact > 0) & (emits[j] | (exact > 1e-3) | (rows[b, j] > 1e-3))
    seen = visible_fraction(patches, elements.centroids[r][chosen],
                            elements.normals[r][chosen], j[chosen], 1, 1.0)[:, 0]
    use = (seen == 1) | emits[j[chosen]]
    made, replaced = np.zeros_like(rows), np.zeros(rows.shape, bool)
    made[b[chosen][use], j[chosen][use]] = (exact[chosen] * seen)[use]
    replaced[b[chosen][use], j[chosen][use]] = True
    kept = np.where(replaced, 0.0, rows)
    every = made + kept * ((rows.sum(1) - made.sum(1)) / kept.sum(1))[:, None]
    assert (made > 0).sum() > len(block) and ((0 < seen) & (seen < 1)).any()
    np.testing.assert_allclose(pruned, every, rtol=1e-12, atol=1e-15)


def test_a_small_lamp_partly_hidden_takes_its_exact_factor_times_the_share_in_view():
    """The room's bulb (216 patches of about 1 cm2) seen from the ceiling past the rim of
    its shade: a 16-cell hemicube gives each patch a whole cell or none, up to 7 times the
    light. ``element_factors`` takes the exact factor times the share of each patch's
    centre and corners in view, which a 256-cell hemicube confirms."""
    patches = prosim.make_patches(prosim.load_scene("room"), max_edge=1.25)
    tree = Hierarchy.of(patches).until(0.25)
    elements = tree.elements()
    names = np.array([m.name for m in patches.materials])
    bulb = np.flatnonzero(names[patches.material] == "bulb")
    ceiling = np.flatnonzero((names[elements.material] == "ceiling") &
                             (np.linalg.norm(elements.centroids[:, :2] - [3.35, 1.95],
                                             axis=1) < 1.6))
    coarse = get_method("hemicube", resolution=16)
    plain = element_factors(tree, coarse, rows=ceiling, exact_where_visible=False)[:, bulb]
    worst = ceiling[np.argsort(-plain.sum(axis=1))[:24]]       # the cells that caught it
    fine = element_factors(tree, get_method("hemicube", resolution=256), rows=worst,
                           exact_where_visible=False)[:, bulb].sum(axis=1)
    ours = element_factors(tree, coarse, rows=worst)[:, bulb].sum(axis=1)
    aliased = plain[np.argsort(-plain.sum(axis=1))[:24]].sum(axis=1)
    assert np.abs(aliased - fine).max() > 3 * fine.max()        # what the cells alone give
    assert np.abs(ours - fine).max() < 0.15 * fine.max()


def test_refining_from_a_uniform_start_keeps_it_and_refuses_other_patches():
    from prosim.adaptive import refine

    room = prosim.make_patches(prosim.load_scene("cube_in_cube"), max_edge=0.7)
    start = Hierarchy.of(room).until(0.4)
    refined = refine(room, get_method("hemicube", resolution=16), threshold=0.2, start=start)
    assert refined.rounds[0][0] == len(start.leaves) and refined.rounds[-1][1] == 0
    assert len(refined.hierarchy.leaves) >= len(start.leaves)
    other = prosim.make_patches(prosim.load_scene("cube_in_cube"), max_edge=0.7)
    with pytest.raises(MeshError, match="same patches"):
        refine(room, "hemicube", start=Hierarchy.of(other))


def test_substructuring_through_a_solid_transmitting_shell():
    from prosim.adaptive import refine

    scene = prosim.load_scene("hollow_pyramid", wall=0.02)
    shell = prosim.make_patches(scene, max_edge=0.8)
    method = get_method("hemicube", resolution=16)
    # a plain solve on a finer mesh, made apart (the 0.8 one is too coarse to agree with)
    finer = prosim.make_patches(scene, max_edge=0.2)
    plain = prosim.solve(finer, prosim.form_factors(finer, "hemicube", resolution=32), "jacobi")
    result = substructure(Hierarchy.of(shell).uniform(1), method)
    walls = [m.name for m in shell.materials].index("walls")
    fine = result.element_solution

    def wall_mean(solution):
        on = solution.patches.material == walls
        return solution.patches.areas[on] @ solution.radiosity[on] / solution.patches.areas[on].sum()

    # the lamp is inside the shell: the room is lit only through it, as the plain solve finds
    assert fine.radiosity[fine.patches.material == walls].min() > 0
    assert wall_mean(fine) == pytest.approx(wall_mean(plain), rel=0.05)
    assert fine.power() == pytest.approx(plain.power(), rel=0.03)
    # the adaptive loop keeps its elements' T rows and computes the new ones: as if afresh,
    # by either criterion (rms sees the lamp through the shell only by its neighbours)
    for criterion, threshold in (("max", 0.01), ("rms", 1e-4)):
        refined = refine(shell, method, threshold=threshold, max_depth=1, criterion=criterion)
        assert len(refined.hierarchy.leaves) > shell.n
        afresh = substructure(refined.hierarchy, method)
        assert np.abs(afresh.element_back_factors).sum() > 0
        assert wall_mean(refined.result.element_solution) == \
            pytest.approx(wall_mean(afresh.element_solution), rel=1e-4)


def test_halving_quads_conserves_area_shares_midpoints_and_halves_sheets_alike(pyramid):
    tree = Hierarchy.of(pyramid).uniform(1)
    leaves = tree.leaves
    quads = leaves[tree.corners[leaves, 3] >= 0]
    sheet = quads[pyramid.twin[tree.patch[quads]] >= 0][:3]
    some = np.union1d(quads[::5], sheet)
    axes = np.arange(len(some)) % 2
    halved = tree.subdivide(some, axes)
    # two children each (and the sheets' other sides too), halving the given axis
    kids = halved.children[some]
    assert np.all(kids[:, :2] >= 0) and np.all(kids[:, 2:] < 0)
    lengths, after = tree.axis_lengths()[some], halved.axis_lengths()[kids[:, 0]]
    pick = np.arange(len(some))
    assert np.allclose(after[pick, axes], lengths[pick, axes] / 2)
    assert np.all(after[pick, 1 - axes] <= lengths[pick, 1 - axes] * (1 + 1e-12))
    elements = halved.elements()
    patch = halved.patch[halved.leaves]
    assert np.allclose(np.bincount(patch, weights=elements.areas, minlength=pyramid.n),
                       pyramid.areas, rtol=1e-12)
    sides = elements.twin >= 0
    assert np.allclose(elements.centroids[elements.twin[sides]], elements.centroids[sides])
    split = np.flatnonzero((halved.children[:len(tree.corners), 0] >= 0) &
                           (tree.children[:, 0] < 0))
    others = np.setdiff1d(split, some)                # the sheets' other sides, halved too
    assert len(others) >= len(sheet) and np.all(halved.children[others, 2] < 0)
    assert np.all(np.isin(tree.patch[others], pyramid.twin[tree.patch[some]]))
    assert len(halved.leaves) == len(leaves) + len(split)
    # splitting beside a halved node reuses its cuts' midpoints: no point of a region
    # twice (no crack), as where every split makes four
    def points_twice(tree):
        leaves = tree.leaves
        used = tree.corners[leaves] >= 0
        region = np.broadcast_to(pyramid.region[tree.patch[leaves]][:, None], used.shape)[used]
        index = tree.corners[leaves][used]
        at = np.round(tree.vertices[index], 9)
        return len(np.unique(np.column_stack([region, index]), axis=0)) - \
            len(np.unique(np.column_stack([region, at]), axis=0))
    assert points_twice(halved.subdivide(halved.leaves)) == 0
    assert points_twice(Hierarchy.of(pyramid).uniform(3)) == 0
    # consistency and location through two-child nodes
    values = np.random.default_rng(3).uniform(0, 1, (len(halved.leaves), 3))
    nodes, areas = halved.node_values(values), halved.areas()
    for node in some:
        two = halved.children[node, :2]
        assert np.allclose(nodes[node], areas[two] @ nodes[two] / areas[two].sum())
    finer = Hierarchy.of(pyramid).uniform(3)
    owner = halved.locate(finer)
    assert np.allclose(np.bincount(owner, weights=finer.elements().areas,
                                   minlength=len(halved.leaves)), elements.areas, rtol=1e-9)
    with pytest.raises(MeshError, match="split where"):
        finer.locate(halved)
    with pytest.raises(MeshError, match="axis must be"):
        tree.subdivide(some, np.full(len(some), 2))
    assert np.all(halved.depths()[kids[:, :2]] == 1.5)      # a halving counts one half


def test_a_uniform_mesh_halves_what_is_too_long_one_way_only(pyramid):
    tree = Hierarchy.of(pyramid).until(0.1)
    leaves = tree.leaves
    bound = tree.axis_lengths()
    assert tree.longest_edges()[leaves].max() <= 0.1 * (1 + 1e-9)
    assert bound[leaves].max() <= 0.1 * (1 + 1e-9)          # the bound holds the edges...
    assert np.all(tree.longest_edges() <= bound.max(axis=1) * (1 + 1e-9))
    split = np.flatnonzero(tree.children[:, 0] >= 0)
    halved = split[tree.children[split, 2] < 0]
    four = np.setdiff1d(split, halved)
    # ...and each split was needed: halved where one axis was too long, four where both
    assert len(halved) and np.all((bound[halved] > 0.1).sum(axis=1) == 1)
    quads = four[tree.corners[four, 3] >= 0]
    assert len(quads) and np.all(bound[quads] > 0.1)
