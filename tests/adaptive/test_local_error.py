"""The ``rms`` criterion's pieces: the error estimate and the direct light it samples."""
import numpy as np
import pytest

import prosim
from prosim.adaptive import direct_light, local_error, refine
from prosim.errors import MeshError
from prosim.formfactors.closed_forms import element_to_rectangle
from prosim.formfactors.elements import emitter_factors
from prosim.patches.hierarchy import Hierarchy
from prosim.photometry import LUMINANCE
from prosim.records import Patches
from prosim.scene import Material

GREY = Material("grey", reflectance=(0.5, 0.5, 0.5))
LAMP = Material("lamp", reflectance=(0.0, 0.0, 0.0), emission=(2.0, 2.0, 2.0))
FLOOR = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
CEILING = [(0, 0, 1), (0, 1, 1), (1, 1, 1), (1, 0, 1)]        # faces down, onto the floor


def _mean_square_by_sampling(polygon, centre, gradient, n=400):
    """(1/A) integral over a parallelogram of (g . (x - c))^2, by a midpoint grid."""
    a, b, _, d = polygon
    s = (np.arange(n) + 0.5) / n
    points = a + s[:, None, None] * (b - a) + s[None, :, None] * (d - a)
    return float(np.mean(((points - centre) @ gradient) ** 2))


def test_a_linear_field_gives_its_exact_mean_square_on_every_element():
    floor = Patches.from_polygons([FLOOR], GREY)
    tree = Hierarchy.of(floor).until(0.2)        # 8 x 8 elements of one region
    elements = tree.elements()
    gradient = np.array([0.3, -0.7, 0.0])
    value = 1.0 + elements.centroids @ gradient          # 0.3 .. 1.3
    radiosity = np.repeat(value[:, None], 3, axis=1)
    assert LUMINANCE.sum() == pytest.approx(1.0)
    white = 2.0                                  # above every value: nothing is clipped
    estimate = local_error(elements, radiosity, white)
    polygons = elements.polygons()
    exact = [_mean_square_by_sampling(polygons[i], elements.centroids[i], gradient)
             for i in range(elements.n)]
    # corner and edge elements too: a linear field is fitted exactly from one side
    assert estimate * white ** 2 == pytest.approx(exact, rel=1e-4)
    # luminance above white shows as white: a field wholly above it changes nothing shown
    assert np.allclose(local_error(elements, radiosity + 2.0, white), 0.0)


def test_direct_light_at_the_samples_is_lamberts_closed_form_and_shadow_rays_cut_it():
    room = Patches.from_polygons([FLOOR, CEILING], [GREY, LAMP])
    tree = Hierarchy.of(room).uniform(1)
    elements = tree.elements()
    first = np.flatnonzero(np.linalg.norm(elements.centroids - [0.25, 0.25, 0], axis=1) < 1e-9)
    samples = direct_light(tree, emitter_factors(tree), room.emission)
    inset = 1e-2
    corners = elements.polygons(first)[0]
    points = np.concatenate([[[0.25, 0.25, 0]], corners + inset * ([0.25, 0.25, 0] - corners)])

    def lit(x, y):       # the lamp overhead as four rectangles with a corner above (x, y)
        return 0.5 * 2.0 * sum(element_to_rectangle(a, b, 1.0)
                               for a in (x, 1 - x) for b in (y, 1 - y))

    assert samples[first[0]] == pytest.approx([lit(x, y) for x, y, _ in points], rel=1e-6)
    lamp = elements.emission.max(axis=1) > 0
    assert np.all(samples[lamp] == 0)            # the lamp's elements face away from it all
    # a small tile half-way up, on the line from the element's centre to the lamp's centre,
    # shades that sample only
    tile = [(0.325, 0.325, 0.5), (0.325, 0.425, 0.5), (0.425, 0.425, 0.5), (0.425, 0.325, 0.5)]
    shaded = Hierarchy.of(Patches.from_polygons([FLOOR, CEILING, tile], [GREY, LAMP, GREY]))
    shaded = shaded.uniform(1)
    at = np.flatnonzero(np.linalg.norm(shaded.elements().centroids - [0.25, 0.25, 0],
                                       axis=1) < 1e-9)
    again = direct_light(shaded, emitter_factors(shaded), shaded.patches.emission)[at[0]]
    assert again[0] == 0 and again[1:] == pytest.approx(samples[first[0]][1:], rel=1e-6)


def test_the_rms_criterion_adds_nothing_in_uniform_light_and_refuses_unknown_criteria():
    furnace = prosim.make_patches(prosim.load_scene("furnace"), max_edge=0.5)
    assert refine(furnace, "hemicube", threshold=1e-6, criterion="rms").rounds == \
        ((furnace.n, 0),)
    with pytest.raises(MeshError, match="criterion is 'worst'.*'max', 'rms'"):
        refine(furnace, "hemicube", criterion="worst")
    with pytest.raises(MeshError, match="e.g. 0.001"):
        refine(furnace, "hemicube", threshold=-1, criterion="rms")


def test_the_rms_criterion_spends_fewer_elements_than_uniform_for_the_same_rms():
    from prosim.adaptive import mesh_error, substructure
    from prosim.formfactors import get_method
    from prosim.photometry import KEY, auto_exposure

    patches = prosim.make_patches(prosim.load_scene("cube_in_cube"), max_edge=0.7)
    method = get_method("hemicube", resolution=16)
    root = Hierarchy.of(patches)
    reference = root.until(0.05)
    exact = substructure(reference, method).element_solution.radiosity
    white = KEY / auto_exposure(reference.elements(), exact)

    def flat_rms(tree, radiosity):
        return mesh_error(tree, radiosity, reference, exact, "flat", white)[0]

    uniform = root.until(0.2)
    uniform_rms = flat_rms(uniform, substructure(uniform, method).element_solution.radiosity)
    by_rms = refine(patches, method, threshold=2e-3, max_depth=64, min_edge=0.1,
                    criterion="rms")
    assert flat_rms(by_rms.hierarchy, by_rms.result.element_solution.radiosity) < uniform_rms
    assert len(by_rms.hierarchy.leaves) < len(uniform.leaves) / 1.5


def test_split_axes_halves_across_the_one_direction_the_light_changes_along():
    from prosim.adaptive import split_axes

    patches = prosim.make_patches(prosim.load_scene("cube_in_cube"), max_edge=0.7)
    tree = Hierarchy.of(patches).uniform(1)
    leaves = tree.leaves
    elements = tree.elements()
    x, y = elements.centroids[:, 0], elements.centroids[:, 1]
    axes_of = tree.axis_vectors(leaves)
    unit = axes_of / np.maximum(np.linalg.norm(axes_of, axis=2), 1e-300)[..., None]
    # quads whose axes run along the box's (the meshing skews some near the holes)
    quad = (tree.corners[leaves, 3] >= 0) & (np.abs(unit).max(axis=2) > 1 - 1e-9).all(axis=1)

    def halved_along(axes):
        picked = axes_of[np.flatnonzero(axes >= 0), axes[axes >= 0]]
        return picked / np.linalg.norm(picked, axis=1)[:, None]

    # light that changes along x only: halve across x wherever x lies in the plane
    along_x = np.repeat((1 + 0.2 * x)[:, None], 3, axis=1)
    axes = split_axes(tree, along_x, white=10.0)
    in_plane = np.abs(elements.normals[:, 0]) < 1e-9
    assert np.all(axes[tree.corners[leaves, 3] < 0] == -1)
    assert quad.sum() > 200 and np.all(axes[quad & in_plane] >= 0)
    assert np.all(axes[quad & ~in_plane] == -1)
    assert np.allclose(np.abs(halved_along(np.where(quad, axes, -1))[:, 0]), 1)
    # as much along y as along x: four children on the floor and ceiling (normal z)
    diagonal = np.repeat((1 + 0.2 * (x + y))[:, None], 3, axis=1)
    axes = split_axes(tree, diagonal, white=10.0)
    flat = np.abs(elements.normals[:, 2]) > 0.99
    assert np.all(axes[quad & flat] == -1)
    # where only one axis is longer than min_edge, that one is halved, whatever the light
    lengths = tree.axis_lengths()[leaves]
    quads = tree.corners[leaves, 3] >= 0
    slimmest = np.argmax(np.where(quads, lengths.max(axis=1) / lengths.min(axis=1), 0))
    cut = np.sqrt(lengths[slimmest].prod())
    axes = split_axes(tree, diagonal, white=10.0, min_edge=cut)
    one = quads & ((lengths[:, 0] > cut * 1.001) != (lengths[:, 1] > cut * 1.001))
    assert one.any() and np.all(axes[one] == np.argmax(lengths[one], axis=1))
    # and never into children more than `aspect` times as long as wide
    axes = split_axes(tree, along_x, white=10.0, aspect=1.0)
    assert np.all(lengths[axes == 0, 0] / 2 >= lengths[axes == 0, 1] * (1 - 1e-9))


def test_halving_across_the_change_spends_fewer_elements_than_four_way_splits():
    from prosim.adaptive import mesh_error, substructure
    from prosim.formfactors import get_method
    from prosim.photometry import KEY, auto_exposure

    patches = prosim.make_patches(prosim.load_scene("cube_in_cube"), max_edge=0.7)
    method = get_method("hemicube", resolution=16)
    reference = Hierarchy.of(patches).until(0.05)
    exact = substructure(reference, method).element_solution.radiosity
    white = KEY / auto_exposure(reference.elements(), exact)
    for threshold in (2e-3, 1.4e-3):
        runs = [refine(patches, method, threshold=threshold, max_depth=64, min_edge=0.1,
                       criterion="rms", anisotropic=anisotropic) for anisotropic in (True, False)]
        (halving, four), (e_halving, e_four) = (
            [len(r.hierarchy.leaves) for r in runs],
            [mesh_error(r.hierarchy, r.result.element_solution.radiosity, reference, exact, "flat",
                        white)[0] for r in runs])
        # cube_in_cube: 718 elements against 848 at 2e-3, 950 against 1184 at 1.4e-3
        assert halving < 0.9 * four and e_halving <= 1.01 * e_four
        tree = runs[0].hierarchy
        assert np.any((tree.children[:, 0] >= 0) & (tree.children[:, 2] < 0))
        assert not np.any((runs[1].hierarchy.children[:, 0] >= 0) &
                          (runs[1].hierarchy.children[:, 2] < 0) &
                          (runs[1].hierarchy.axis_lengths() > 0.1 * 1.001).all(axis=1))
