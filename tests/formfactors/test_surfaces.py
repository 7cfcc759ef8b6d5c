"""View factors between meshes of many triangles (issue 24): the near pairs exact, the far
ones by the kernel at their centroids; against closed forms, against the exact path, and
bookkeeping (no pair lost or counted twice)."""
import numpy as np
import pytest

from prosim import Patches
from prosim.bench.viewfactors import disc, plate
from prosim.formfactors import closed_forms as cf
from prosim.formfactors import view_factor
from prosim.formfactors.polygons import polygon_to_polygon
from prosim.formfactors.surfaces import surface_exchange
from tests.formfactors.cases import GREY, regular_polygon

FLOOR = plate(24, lambda u, v: (u, v, 0))                         # 1 152 triangles
ABOVE = plate(24, lambda u, v: (v, u, 1.0))                       # facing down
WALL = plate(24, lambda u, v: (v, 0, u))                          # shares the edge y = 0


@pytest.mark.parametrize("receiver, exact", [(ABOVE, cf.parallel_rectangles(1, 1, 1)),
                                             (WALL, cf.perpendicular_rectangles(1, 1, 1))])
def test_meshes_of_many_triangles_within_1e4_of_the_closed_forms(receiver, exact):
    factor = view_factor(FLOOR, receiver)
    assert "centroids" in factor.reason                              # the fast path
    assert factor == pytest.approx(exact, abs=1e-4)


def test_discs_against_the_whole_polygons_contour_integral():
    lower, upper = regular_polygon(1.0, 96, 0.0), regular_polygon(0.5, 96, 0.8, up=False)
    whole = polygon_to_polygon(lower[None], upper[None])[0] / (48 * np.sin(2 * np.pi / 96))
    rings = [disc(polygon, 8) for polygon in (lower, upper)]   # 96 x 15 triangles
    factor = view_factor(rings[0], rings[1])
    assert "centroids" in factor.reason
    assert factor == pytest.approx(whole, abs=1e-4)


def test_with_every_pair_exact_it_is_the_analytic_path_and_reciprocal():
    floor, wall = plate(6, lambda u, v: (u, v, 0)), plate(6, lambda u, v: (v, 0, u))
    patches = Patches.from_polygons(floor + wall, GREY)
    e, r = np.arange(72), np.arange(72, 144)
    everything, exact = surface_exchange(patches, e, r, ratio=1e9)
    assert 0 < exact <= 72 * 72                    # all that may see each other: exactly
    reference = view_factor(floor, wall, method="analytic")
    assert everything / 1.0 == pytest.approx(float(reference), rel=1e-12)
    assert surface_exchange(patches, r, e)[0] == pytest.approx(surface_exchange(patches, e, r)[0],
                                                               rel=1e-12)
    assert surface_exchange(patches, e, r, ratio=1e9)[0] == pytest.approx(
        surface_exchange(patches, e, r)[0], abs=1e-4)


SIDE = 0.2 ** 0.5


def shade(n, side=SIDE, height=0.5, shift=0.0):
    """A square of ``side`` centred over the plates (shifted along x), facing down."""
    low = 0.5 - side / 2
    return plate(n, lambda u, v: (low + shift + side * v, low + side * u, height))


def test_the_midway_shade_closed_form_is_c11_without_it_and_agrees_with_monte_carlo():
    assert cf.squares_shaded_midway(1.0, 0.0) == pytest.approx(cf.parallel_rectangles(1, 1, 1),
                                                               rel=1e-14)
    assert cf.squares_shaded_midway(2.0, 0.0) == pytest.approx(cf.parallel_rectangles(1, 1, 2),
                                                               rel=1e-14)
    assert cf.squares_shaded_midway(1.0, 1.0) == 0.0            # a shade as large: all hidden
    rng = np.random.default_rng(3)
    p, q = rng.random((2, 2_000_000, 2))
    d2 = ((q - p) ** 2).sum(axis=1) + 1.0
    seen = ~(np.abs((p + q) / 2 - 0.5) < SIDE / 2).all(axis=1)
    kernel = seen / (np.pi * d2 ** 2)
    estimate, sigma = kernel.mean(), kernel.std() / np.sqrt(len(kernel))
    assert abs(cf.squares_shaded_midway(1.0, SIDE) - estimate) < 4 * sigma      # sigma ~ 6e-5
    with pytest.raises(Exception, match="shade"):
        cf.squares_shaded_midway(1.0, 1.5)


def test_coaxial_cylinders_closed_form_is_what_prisms_approach_as_one_over_sides_squared():
    from prosim.bench.viewfactors import prism

    smooth = cf.coaxial_cylinders(0.5, 1.0, 1.0)
    errors = [float(view_factor(prism(0.5, 0, True, sides), prism(1.0, 0, False, sides),
                                method="analytic")) - smooth for sides in (24, 48)]
    assert errors[0] > errors[1] > 0 and errors[0] / errors[1] == pytest.approx(4, rel=0.05)
    assert cf.coaxial_cylinders(0.5, 1.0, 1e4) == pytest.approx(1.0, abs=1e-4)   # long: all
    with pytest.raises(Exception, match="r_inner < r_outer"):
        cf.coaxial_cylinders(1.0, 0.5, 1.0)


def test_blocked_meshes_by_shadow_rays_within_1e4_of_the_closed_form():
    factor = view_factor(FLOOR, ABOVE, obstacles=shade(6))          # 1 152 triangles each
    assert "shadow rays" in factor.reason and factor.method == "surfaces"
    assert factor == pytest.approx(cf.squares_shaded_midway(1.0, SIDE), abs=1e-4)
    assert float(view_factor(FLOOR, ABOVE, obstacles=shade(6))) == float(factor)   # same rays


def test_an_obstacle_out_of_every_view_changes_nothing_and_one_over_all_hides_all():
    free = float(view_factor(FLOOR, ABOVE))
    aside = view_factor(FLOOR, ABOVE, obstacles=shade(2, side=0.3, height=0.5, shift=3.0))
    assert float(aside) == pytest.approx(free, rel=1e-12)
    over_all = plate(4, lambda u, v: (-1 + 3 * v, -1 + 3 * u, 0.5))
    assert float(view_factor(FLOOR, ABOVE, obstacles=over_all)) == 0.0


def test_spatial_order_keeps_runs_together():
    from prosim.formfactors.surfaces import spatial_order

    points = np.random.default_rng(0).random((1000, 3)) * [10, 1, 1]
    order = spatial_order(points, leaf=64)
    assert sorted(order) == list(range(1000))
    spans = [np.ptp(points[order[k:k + 64], 0]) for k in range(0, 1000, 64)]
    assert max(spans) < 2.5                # runs of 64 of 1000 points along 10: short pieces


def test_the_second_order_term_matches_a_fine_gauss_rule_where_the_centroids_do_not():
    from prosim.formfactors.sampling import sample_points
    from prosim.formfactors.surfaces import _gauss_exchange, _moment_exchange, second_moments

    floor = plate(2, lambda u, v: (u, v, 0))                         # triangles of side 1/2
    tilted = [p @ np.array([[1, 0, 0], [0, 0.8, 0.6], [0, -0.6, 0.8]]) + [0.3, 0.2, 3.0]
              for p in plate(2, lambda u, v: (v, u, 0))]             # 3 away, turned
    patches = Patches.from_polygons(floor + tilted, GREY)
    i, j = np.repeat(np.arange(8), 8), np.tile(np.arange(8, 16), 8)
    fine = _gauss_exchange(*sample_points(patches, np.arange(16), 6), patches.normals,
                           patches.areas, i, j)
    moments, centroids = (_moment_exchange(patches.centroids, patches.normals, patches.areas,
                                           m * second_moments(patches), i, j) for m in (1, 0))
    gauss = _gauss_exchange(*sample_points(patches, np.arange(16), 2), patches.normals,
                            patches.areas, i, j)
    error = {name: np.abs(x / fine - 1).max() for name, x in
             (("moments", moments), ("centroids", centroids), ("gauss", gauss))}
    # measured: centroids 5.0e-3, the second-order term 2.5e-4, 2 x 2 Gauss 1.3e-4
    assert error["moments"] < error["centroids"] / 10 and error["moments"] < 2 * error["gauss"]


def test_coaxial_cylinders_through_the_fast_path_within_1e4_of_their_facets():
    from prosim.bench.viewfactors import prism

    facets = view_factor(prism(0.5, 0, True), prism(1.0, 0, False))      # 96 x 96, exact
    factor = view_factor(prism(0.5, 8, True), prism(1.0, 8, False))      # 1 536 triangles
    assert "centroids" in factor.reason and "exact" in facets.reason
    assert factor == pytest.approx(float(facets), abs=1e-4)
