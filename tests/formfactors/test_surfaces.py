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
