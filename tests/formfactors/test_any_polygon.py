"""Any planar polygon (k >= 3, convex or not) in ``Patches.from_polygons`` and
``view_factor``, and ``view_factor(method="auto")`` (issue 24)."""
import numpy as np
import pytest

from prosim import Patches
from prosim.errors import MeshError
from prosim.formfactors import closed_forms as cf
from prosim.formfactors import view_factor
from prosim.formfactors.polygons import polygon_to_polygon
from tests.formfactors.cases import GREY, regular_polygon

# an L of area 3 in z = 0, facing up: non-convex, six corners
ELL = np.array([(0, 0, 0), (2, 0, 0), (2, 1, 0), (1, 1, 0), (1, 2, 0), (0, 2, 0)], float)


def square(x0, y0, side, z, up=True):
    p = np.array([(x0, y0, z), (x0 + side, y0, z), (x0 + side, y0 + side, z),
                  (x0, y0 + side, z)], float)
    return p if up else p[::-1]


def test_a_polygon_is_split_into_triangles_that_keep_its_area_normal_and_region():
    disc = regular_polygon(1.0, 128, 0.0)
    dart = np.array([(0, 0, 0), (2, 1, 0), (0, 2, 0), (0.5, 1, 0)], float)   # non-convex quad
    patches = Patches.from_polygons([disc, ELL, square(3, 3, 1, 0), dart[::-1]], GREY)
    assert np.bincount(patches.region).tolist() == [126, 4, 1, 2]
    for region, area in enumerate([64 * np.sin(2 * np.pi / 128), 3.0, 1.0, 1.5]):
        assert patches.areas[patches.region == region].sum() == pytest.approx(area, rel=1e-12)
    up = patches.region < 3
    assert np.allclose(patches.normals[up], [0, 0, 1])
    assert np.allclose(patches.normals[~up], [0, 0, -1])        # given clockwise: facing down
    assert (patches.corners[patches.region == 3, 3] == -1).all()  # the dart: two triangles


def test_non_planar_and_self_crossing_polygons_are_refused_by_number():
    bent = ELL.copy()
    bent[3, 2] = 0.1
    with pytest.raises(MeshError, match="polygon 1 is not planar"):
        Patches.from_polygons([ELL, bent], GREY)
    bowtie = np.array([(0, 0, 0), (1, 1, 0), (1, 0, 0), (0, 1, 0)], float)
    star = regular_polygon(1.0, 5, 0.0)[[0, 2, 4, 1, 3]]          # a pentagram
    for polygon in (bowtie, star):
        with pytest.raises(MeshError, match="polygon 0 .* crosses itself"):
            Patches.from_polygons([polygon], GREY)


def test_split_polygons_give_the_whole_polygons_contour_integral():
    # the contour integral taken over each 128-gon whole, against the sum over the
    # triangles view_factor splits them into: the same to rounding
    lower, upper = regular_polygon(1.0, 128, 0.0), regular_polygon(0.5, 128, 0.8, up=False)
    whole = polygon_to_polygon(lower[None], upper[None])[0] / (64 * np.sin(2 * np.pi / 128))
    split = view_factor([lower], [upper])
    assert split == pytest.approx(whole, rel=1e-11)
    assert split == pytest.approx(cf.coaxial_discs(1.0, 0.5, 0.8), rel=2e-4)   # O(1/k^2)


def test_a_non_convex_polygon_is_the_sum_of_its_convex_parts_and_reciprocal():
    target = square(0.25, 0.25, 1.5, 1.0, up=False)
    whole = view_factor([ELL], [target])
    parts = [square(0, 0, 1, 0), square(1, 0, 1, 0), square(0, 1, 1, 0)]
    assert whole == pytest.approx(view_factor(parts, [target]), rel=1e-12)
    back = view_factor([target], [ELL])
    assert 3.0 * whole == pytest.approx(1.5 ** 2 * back, rel=1e-12)


def test_auto_is_analytic_without_obstacles_and_sees_them_with():
    lower, upper = square(0, 0, 1, 0), square(0, 0, 1, 1, up=False)
    free = view_factor([lower], [upper])
    assert (free.method, free.reason) == ("analytic", "no obstacles: exact")
    assert free == pytest.approx(cf.parallel_rectangles(1, 1, 1), rel=1e-12)
    screen = [square(-1, -1, 3, 0.5), square(-1, -1, 3, 0.5, up=False)]
    blocked = view_factor([lower], [upper], obstacles=screen)
    assert blocked.method == "nishita" and "obstacles" in blocked.reason
    assert blocked == 0.0
    aside = [square(5, 5, 1, 0.5), square(5, 5, 1, 0.5, up=False)]
    assert view_factor([lower], [upper], obstacles=aside) == pytest.approx(free, rel=1e-9)
    given = view_factor([lower], [upper], method="analytic")
    assert (given.method, given.reason) == ("analytic", "given")
