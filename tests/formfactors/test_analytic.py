"""The analytic method against Howell's closed forms, at ordinary and extreme proportions."""
import numpy as np
import pytest
from scipy import integrate

from prosim import Patches
from prosim.formfactors import closed_forms as cf
from prosim.formfactors import form_factors, get_method, view_factor
from prosim.formfactors.base import FormFactorError
from prosim.formfactors.polygons import point_to_polygon, polygon_to_polygon
from tests.formfactors.cases import (GREY, facing_rectangles, hinged_rectangles,
                                     regular_polygon, unit_cube)


def analytic_factor(poly_i, poly_j):
    """F_ij through the public method (the far-pair rule included)."""
    patches = Patches.from_polygons([poly_i, poly_j], GREY)
    return get_method("analytic").row(patches, 0)[1]


@pytest.mark.parametrize("a, b, c, rel", [
    (1, 1, 1, 1e-9), (2, 1, 0.5, 1e-9), (1, 1, 0.1, 1e-9), (1, 3, 2, 1e-9),
    (1, 1, 1e-3, 1e-6), (1, 1, 1e3, 1e-6),          # plates 1e-3 and 1e3 widths apart
    (1, 1000, 1, 1e-6), (1e-3, 1, 1, 1e-6),          # strips of aspect 1000:1
])
def test_parallel_rectangles(a, b, c, rel):
    assert analytic_factor(*facing_rectangles(a, b, c)) == \
        pytest.approx(cf.parallel_rectangles(a, b, c), rel=rel)


def test_two_unit_squares_at_unit_distance():
    assert analytic_factor(*facing_rectangles(1, 1, 1)) == pytest.approx(0.19982489569838738,
                                                                         rel=1e-12)


@pytest.mark.parametrize("length, w_i, w_j, rel", [
    (1, 1, 1, 1e-9), (1, 2, 0.5, 1e-9), (2, 0.5, 1.5, 1e-9),
    (1, 1e-3, 1, 1e-6), (1000, 1, 1, 1e-6), (1, 1, 1000, 1e-6),
])
def test_perpendicular_rectangles_sharing_an_edge(length, w_i, w_j, rel):
    assert analytic_factor(*hinged_rectangles(length, w_i, w_j)) == \
        pytest.approx(cf.perpendicular_rectangles(length, w_i, w_j), rel=rel)


def test_nearly_coplanar_rectangles_sharing_an_edge():
    # 0.1 degree short of coplanar: they barely see each other; reference by adaptive
    # quadrature of Lambert's exact point-to-polygon factor over the first rectangle
    i, j = hinged_rectangles(1, 1, 1, dihedral=179.9)
    lambert = lambda y, x: point_to_polygon(np.array([[x, y, 0.0]]), np.array([[0, 0, 1.0]]),
                                            j[None])[0]
    reference, _ = integrate.dblquad(lambert, 0, 1, 0, 1, epsabs=1e-15, epsrel=1e-10)
    assert analytic_factor(i, j) == pytest.approx(reference, rel=1e-6)
    assert 0 < reference < 1e-6


@pytest.mark.parametrize("a, b, c", [(1, 1, 1), (2, 0.5, 0.01), (1, 1, 100), (3, 1e-3, 1)])
def test_differential_element_to_rectangle(a, b, c):
    rect = np.array([[[0, 0, c], [0, b, c], [a, b, c], [a, 0, c]]], float)
    value = point_to_polygon(np.zeros((1, 3)), np.array([[0, 0, 1.0]]), rect)[0]
    assert value == pytest.approx(cf.element_to_rectangle(a, b, c), rel=1e-12)


def test_coaxial_discs_converge_at_the_faceting_order():
    # N-gons approach the discs with an O(1/N^2) error in area and so in the factor
    exact = cf.coaxial_discs(1.0, 0.5, 0.8)
    errors = []
    for sides in (64, 128, 256):
        lower = regular_polygon(1.0, sides, 0.0, up=True)
        upper = regular_polygon(0.5, sides, 0.8, up=False)
        area = 0.5 * sides * np.sin(2 * np.pi / sides)
        errors.append(abs(polygon_to_polygon(lower[None], upper[None])[0] / area - exact))
    slopes = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.allclose(slopes, 2.0, atol=0.05)
    assert errors[-1] < 1e-4


def test_closed_cube_rows_sum_to_one_and_reciprocity_is_exact():
    patches = unit_cube(4)
    F = form_factors(patches, "analytic")
    assert np.abs(F.row_sums() - 1).max() < 1e-12
    assert F.reciprocity_error() < 1e-14
    assert np.all(F.self_factors() == 0)
    assert F.matrix.min() >= 0
    # whole faces: opposite 0.19982..., adjacent 0.20004...
    face = np.repeat(np.arange(6), 16)
    per_face = np.array([[F.matrix[face == a][:, face == b].sum() / 16 for b in range(6)]
                         for a in range(6)])
    assert per_face[0, 1] == pytest.approx(cf.parallel_rectangles(1, 1, 1), rel=1e-12)
    assert per_face[0, 2] == pytest.approx(cf.perpendicular_rectangles(1, 1, 1), rel=1e-12)


def test_rows_match_the_matrix():
    patches = unit_cube(2, inner=0.5)
    method = get_method("analytic")
    F = method.matrix(patches)
    for i in (0, 7, patches.n - 1):
        assert np.allclose(method.row(patches, i), F.matrix[i], rtol=1e-13, atol=1e-16)


def test_patches_that_cannot_see_each_other_exchange_nothing():
    lower, upper = facing_rectangles(1, 1, 1)
    # facing away (the upper one turned round), back to back, and coplanar side by side
    assert analytic_factor(lower, upper[::-1]) == 0.0
    assert analytic_factor(lower, lower[::-1] - [0, 0, 0.5]) == 0.0
    assert analytic_factor(lower, lower + [2, 0, 0]) == 0.0
    # coincident, facing each other with no gap: one plane, so nothing (documented)
    assert analytic_factor(lower, lower[::-1]) == 0.0


def test_a_patch_straddling_the_plane_of_another_counts_only_its_front_part():
    lower, _ = facing_rectangles(1, 1, 1)
    # a vertical square whose bottom half hangs below the plane z = 0, beside the lower one
    wall = np.array([[1.5, 0, -0.5], [1.5, 1, -0.5], [1.5, 1, 0.5], [1.5, 0, 0.5]])[::-1]
    top_half = np.array([[1.5, 0, 0], [1.5, 1, 0], [1.5, 1, 0.5], [1.5, 0, 0.5]])[::-1]
    assert analytic_factor(lower, wall) == pytest.approx(analytic_factor(lower, top_half),
                                                        rel=1e-12)


def test_view_factor_between_surfaces_and_its_errors():
    lower, upper = facing_rectangles(1, 1, 1)
    # the same squares cut in four: area weighting gives the whole-square value
    quarters = [lower[0] + np.array([[0, 0, 0], [0.5, 0, 0], [0.5, 0.5, 0], [0, 0.5, 0]]) + off
                for off in ([0, 0, 0], [0.5, 0, 0], [0, 0.5, 0], [0.5, 0.5, 0])]
    assert view_factor(quarters, [upper]) == pytest.approx(cf.parallel_rectangles(1, 1, 1),
                                                           rel=1e-12)
    with pytest.raises(FormFactorError, match="ignores occlusion"):
        view_factor([lower], [upper], obstacles=[lower + [0, 0, 0.5]], method="analytic")


def test_unknown_methods_and_knobs_list_the_valid_ones():
    with pytest.raises(FormFactorError, match="valid methods: .*analytic"):
        form_factors(unit_cube(1), "radiance")
    with pytest.raises(FormFactorError, match="its knobs: tol"):
        form_factors(unit_cube(1), "analytic", resolution=64)
    with pytest.raises(FormFactorError, match="tol"):
        get_method("analytic", tol=-1)
    with pytest.raises(FormFactorError, match="Patches"):
        get_method("analytic").matrix(np.eye(3))


@pytest.mark.parametrize("tolerance", [0.02, 0.005])
def test_inside_a_sphere_caps_see_each_other_in_proportion_to_area(tolerance):
    from build123d import Sphere

    from prosim.scene.faceting import facet_solid

    vertices, triangles, _ = facet_solid(Sphere(1.0), tolerance)
    patches = Patches.from_polygons(list(vertices[triangles[:, ::-1]]), GREY)  # facing in
    z = patches.centroids[:, 2]
    north, south = np.flatnonzero(z > 0.8), np.flatnonzero(z < -0.8)
    method = get_method("analytic")
    F = np.stack([method.row(patches, i) for i in north])
    # the faceted sphere is convex and closed: every row sums to one
    assert np.abs(F.sum(axis=1) - 1).max() < 1e-12
    # on a sphere F_ij = A_j / A_sphere; the facets approach it as the faceting refines
    a = patches.areas
    cap_to_cap = (a[north, None] * F[:, south]).sum() / a[north].sum()
    assert cap_to_cap == pytest.approx(a[south].sum() / a.sum(), rel=tolerance / 2)


def test_offset_rectangles_match_the_rectilinear_closed_form():
    # the closed form first reproduces Howell's two catalogue entries
    lower, upper = facing_rectangles(1, 1, 1)
    assert cf.rectilinear_polygons(lower, upper) == pytest.approx(cf.parallel_rectangles(1, 1, 1),
                                                                  rel=1e-14)
    wall = np.array([[0, 0, 0], [0, 1, 0], [0, 1, 1], [0, 0, 1]], float)
    assert cf.rectilinear_polygons(lower, wall) == pytest.approx(
        cf.perpendicular_rectangles(1, 1, 1), rel=1e-14)
    # then every kind of pair of a cube's patches: shared edges, corners, offsets, far
    patches = unit_cube(4)
    rng = np.random.default_rng(3)
    i = np.concatenate([[0, 0, 3, 5], rng.integers(0, patches.n, 40)])
    j = np.concatenate([[16, 19, 35, 90], rng.integers(0, patches.n, 40)])
    keep = (i // 16) != (j // 16)          # patches of one face do not see each other
    for tol in (1e-12, 1e-9):
        F = get_method("analytic", tol=tol).matrix(patches).matrix
        for a, b in zip(i[keep], j[keep]):
            exact = cf.rectilinear_polygons(patches.polygons([a])[0], patches.polygons([b])[0])
            assert F[a, b] * patches.areas[a] == pytest.approx(exact, abs=max(tol, 1e-15), rel=1e-9)


def test_kernel_rules_keep_within_their_declared_error_bound():
    # every order analytic may use for far pairs, on every far pair of a cube, against the
    # contour integral: relative error <= KERNEL_BOUND (2 ratio)^(-2 m)
    from prosim.formfactors import analytic
    from prosim.formfactors.geometry import patch_geometry
    from prosim.formfactors.polygons import polygon_to_polygon

    patches = unit_cube(8)
    geo = patch_geometry(patches)
    i, j = np.triu_indices(patches.n, 1)
    keep = (i // 64) != (j // 64)
    i, j = i[keep], j[keep]
    ratio = np.linalg.norm(patches.centroids[i] - patches.centroids[j], axis=1) / \
        (2 * np.maximum(geo.radius[i], geo.radius[j]))
    i, j, ratio = i[ratio > 2], j[ratio > 2], ratio[ratio > 2]
    exact = polygon_to_polygon(geo.polygons[i], geo.polygons[j])
    for m in analytic.KERNEL_ORDERS:
        rule = analytic._kernel_exchange(patches, geo, i, j, m, False)
        scaled = np.abs(rule / exact - 1) * (2 * ratio) ** (2 * m)
        assert scaled.max() <= analytic.KERNEL_BOUND
        assert scaled.max() > analytic.KERNEL_BOUND / 100   # the bound is not vacuous either
