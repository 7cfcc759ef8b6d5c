"""The fast paths the hierarchical links take give what the general ones give: the source
clipped once per receiver plane, contour integrals to fewer digits, and shadow rays as
Embree occlusion queries."""
import numpy as np

from prosim.formfactors.polygons import (clip_to_front, front_point_to_polygon,
                                         point_to_polygon, polygon_to_polygon)
from prosim.formfactors.visibility import Visibility
from prosim.testing import unit_cube


def _tilted_squares(rng, b):
    """(b, 4, 3) unit squares at random places and tilts, counter-clockwise about their
    normals; many straddle the plane z = 0."""
    corners = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float) - 0.5
    out = []
    for _ in range(b):
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        q *= np.sign(np.linalg.det(q))
        out.append(corners @ q.T + rng.normal(scale=0.8, size=3) + [0, 0, 0.3])
    return np.array(out)


def test_clipping_once_per_plane_is_clipping_per_point():
    """Points of one plane (z = 0, facing +z) share one clip of the source."""
    rng = np.random.default_rng(1)
    b, q = 200, 9
    source = _tilted_squares(rng, b)
    points = np.c_[rng.uniform(-1, 1, (b * q, 2)), np.zeros(b * q)]
    normals = np.tile([0, 0, 1.0], (b * q, 1))
    front = clip_to_front(source, np.zeros((b, 3)), np.tile([0, 0, 1.0], (b, 1)))
    fast = front_point_to_polygon(points, normals, np.repeat(front, q, axis=0))
    slow = point_to_polygon(points, normals, np.repeat(source, q, axis=0))
    assert np.any(front[:, :, 2].min(axis=1) < front[:, :, 2].max(axis=1))   # some cut
    assert np.any(slow > 0) and np.any(slow == 0)
    assert np.allclose(fast, slow, rtol=1e-12, atol=1e-15)


def test_contour_integrals_to_ten_digits():
    """digits=10 (the links') is within 1e-6 relative of the default's 12 digits, on
    pairs that share an edge, touch at a corner, or are far apart."""
    square = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    wall = np.array([[0, 0, 0], [0, 1, 0], [0, 1, 1], [0, 0, 1]], float)     # shared edge
    corner = wall + [0, 1, 0]                                                 # a corner
    far = square[::-1] + [0.3, 0.2, 2.5]                                      # facing, far
    small = square[::-1] * 0.01 + [0.5, 0.5, 0.05]                           # tiny, near
    poly_i = np.array([square, square, square, square])
    poly_j = np.array([wall, corner, far, small])
    exact = polygon_to_polygon(poly_i, poly_j)
    fewer = polygon_to_polygon(poly_i, poly_j, digits=10)
    assert np.all(exact > 0)
    assert np.allclose(fewer, exact, rtol=1e-6, atol=0)
    assert np.isclose(exact[0], 0.20004377607540316, rtol=1e-10)   # Howell C-14, unit pair


def test_occlusion_query_agrees_with_first_hits():
    """A segment is clear where the first hit along it is beyond its end (by first_patch's
    ray casting), across a cube with a block inside."""
    patches = unit_cube(3, inner=0.4)
    vis = Visibility(patches)
    rng = np.random.default_rng(2)
    a = rng.uniform(0.02, 0.98, (4000, 3))
    b = rng.uniform(0.02, 0.98, (4000, 3))
    clear = vis.unblocked(a, b)
    d = b - a
    length = np.linalg.norm(d, axis=1)
    tri, ray, where = vis.intersector.intersects_id(
        a - vis.centre, d / length[:, None], multiple_hits=False, return_locations=True)
    first = np.full(len(a), np.inf)
    first[ray] = np.linalg.norm(where - (a - vis.centre)[ray], axis=1)
    assert 0.2 < clear.mean() < 0.95
    assert np.array_equal(clear, first >= length - 2 * vis.offset)
