"""The patch / element hierarchy and substructuring (Cohen et al. 1986)."""
import numpy as np
import pytest

import prosim
from prosim.adaptive import element_factors, substructure
from prosim.errors import MeshError
from prosim.formfactors import get_method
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
    assert np.allclose(result.elements.radiosity, 1 / (1 - 0.5), rtol=1e-9)
    # the patches' radiosity is the area mean of their elements' (exactly, by construction)
    pyramid = prosim.make_patches(prosim.load_scene("hollow_pyramid"), max_edge=0.8)
    tree = Hierarchy.of(pyramid).uniform(1)
    result = substructure(tree, get_method("hemicube", resolution=16))
    mean = tree.node_values(result.elements.radiosity)[:pyramid.n]
    assert np.allclose(mean, result.patches.radiosity, rtol=1e-10)
    walls = result.elements.patches.material == \
        [m.name for m in pyramid.materials].index("walls")
    assert result.elements.radiosity[walls].min() > 0       # through the sheet, as before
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
    assert splits[-1] == 0 and counts[-1] > room.n and tree.level.max() <= 2
    # the elements left coarse are those across which the light hardly changes
    final = refined.result.elements
    from prosim.render.tonemap import KEY, auto_exposure
    white = KEY / auto_exposure(final.patches, final.radiosity)
    coarse = tree.level[tree.leaves] < 2
    assert contrast(final.patches, final.radiosity, white)[coarse].max() <= 0.1
    # the budget holds
    small = refine(room, method, threshold=0.01, max_depth=3, budget=600)
    assert len(small.hierarchy.leaves) <= 600 + 3 * 4
    with pytest.raises(ValueError, match="threshold"):
        refine(room, method, threshold=0)
