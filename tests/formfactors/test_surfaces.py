"""View factors between meshes of many triangles (issue 24): the near pairs exact, the far
ones by the kernel at their centroids; against closed forms, against the exact path, and
bookkeeping (no pair lost or counted twice)."""
import numpy as np
import pytest

from prosim import Patches
from prosim.formfactors import closed_forms as cf
from prosim.formfactors import view_factor
from prosim.formfactors.polygons import polygon_to_polygon
from prosim.formfactors.surfaces import surface_exchange
from tests.formfactors.cases import GREY, regular_polygon


def plate(n, frame):
    """The unit square cut into n x n squares of two triangles, mapped by frame(u, v)."""
    g = np.linspace(0, 1, n + 1)
    out = []
    for a in range(n):
        for b in range(n):
            p = [frame(g[a], g[b]), frame(g[a + 1], g[b]), frame(g[a + 1], g[b + 1]),
                 frame(g[a], g[b + 1])]
            out += [np.array([p[0], p[1], p[2]], float), np.array([p[0], p[2], p[3]], float)]
    return out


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
    rings = []
    for polygon in (lower, upper):         # each disc as 96 x 8 triangles in rings
        c = polygon.mean(axis=0)
        parts = []
        for t0, t1 in zip(np.linspace(0, 1, 9)[:-1], np.linspace(0, 1, 9)[1:]):
            inner, outer = c + t0 * (polygon - c), c + t1 * (polygon - c)
            for k in range(len(polygon)):
                q = [inner[k], outer[k], outer[(k + 1) % 96], inner[(k + 1) % 96]]
                parts += [np.array([q[0], q[1], q[2]])] if t0 == 0 else \
                    [np.array([q[0], q[1], q[2]]), np.array([q[0], q[2], q[3]])]
        rings.append(parts)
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
