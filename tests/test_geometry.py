"""prosim.geometry: the union-find, point merging, polygon geometry and checks, topology."""
import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from prosim import MeshError
from prosim.geometry import (check_polygon, merge_close_points, open_edges, polygon_edges,
                             polygon_geometry, union_find, vertex_polygons)


def smallest_of_component(count, pairs):
    """(count,) int: the smallest item connected to each item, by scipy's connected components."""
    pairs = np.asarray(pairs, dtype=int).reshape(-1, 2)
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(count, count))
    _, labels = connected_components(graph, directed=False)
    smallest = np.full(labels.max() + 1, count)
    np.minimum.at(smallest, labels, np.arange(count))
    return smallest[labels]


@pytest.mark.parametrize("seed", range(20))
def test_union_find_matches_connected_components(seed):
    rng = np.random.default_rng(seed)
    count = int(rng.integers(1, 200))
    pairs = rng.integers(0, count, size=(int(rng.integers(0, 2 * count)), 2))
    pairs[: len(pairs) // 5, 1] = pairs[: len(pairs) // 5, 0]     # some self-pairs
    assert np.array_equal(union_find(count, pairs), smallest_of_component(count, pairs))


def test_union_find_edge_cases():
    assert np.array_equal(union_find(4, np.zeros((0, 2), int)), np.arange(4))
    assert np.array_equal(union_find(3, []), np.arange(3))
    assert np.array_equal(union_find(3, [[1, 1], [2, 2]]), np.arange(3))
    assert union_find(0, []).shape == (0,)
    # a long chain given from its far end: every item's root is the first item
    chain = np.stack([np.arange(999, 0, -1), np.arange(998, -1, -1)], axis=1)
    assert np.array_equal(union_find(1000, chain), np.zeros(1000))
    assert np.array_equal(union_find(5, [[4, 2], [3, 1]]), [0, 1, 2, 1, 2])


def test_merge_close_points_merges_within_tolerance_only():
    points = np.array([[0, 0, 0], [1, 0, 0], [0, 0, 0.5e-9], [1, 0, 3e-9],
                       [0, 0, 1.3e-9], [0, 1, 0]], float)
    unique, inverse = merge_close_points(points, 1e-9)
    # 0, 2 and (through 2) 4 are one point; 3 is 3e-9 from 1: apart
    assert np.array_equal(inverse, [0, 1, 0, 2, 0, 3])
    assert np.array_equal(unique, points[[0, 1, 3, 5]])
    assert np.abs(unique[inverse] - points).max() <= 2e-9
    # the tolerance is relative to the bounding box (at least 1): 1e-8 in a box 10 high
    points[5] = [0, 10, 0]
    _, inverse = merge_close_points(points, 1e-9)
    assert np.array_equal(inverse, [0, 1, 0, 1, 0, 2])
    unique, inverse = merge_close_points(np.zeros((0, 3)))
    assert unique.shape == (0, 3) and inverse.shape == (0,)


def test_polygon_geometry_of_a_triangle_and_a_quad():
    vertices = np.array([[0, 0, 0], [2, 0, 0], [0, 3, 0],                # triangle in z = 0
                         [0, 0, 1], [0, 0, 2], [0, 4, 3], [0, 4, 1]], float)  # trapezoid in x = 0
    corners = np.array([[0, 1, 2, -1], [3, 6, 5, 4]])
    normals, areas, centroids = polygon_geometry(vertices, corners)
    assert np.allclose(areas, [3.0, 4 * (1 + 2) / 2])
    assert np.allclose(normals, [[0, 0, 1], [1, 0, 0]])
    # trapezoid: parallel sides 1 (at y = 0) and 2 (at y = 4): its centroid is at
    # y = h (b + 2a) / 3 (a + b)
    assert np.allclose(centroids, [[2 / 3, 1, 0], [0, 4 * (1 + 2 * 2) / (3 * 3), 16 / 9]])
    # the other orientation flips the normal
    assert np.allclose(polygon_geometry(vertices, corners[:, [2, 1, 0, 3]][:1])[0], [[0, 0, -1]])


def test_check_polygon_errors():
    square = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    assert check_polygon(0, square, 1e-9).dtype == float
    pentagon = [[0, 0, 0], [1, 0, 0], [1.5, 1, 0], [0.5, 2, 0], [-0.5, 1, 0]]
    assert check_polygon(0, pentagon, 1e-9).shape == (5, 3)      # any k >= 3
    with pytest.raises(MeshError, match=r"polygon 7 has shape \(2, 3\); give \(k, 3\) corners, k >= 3"):
        check_polygon(7, np.zeros((2, 3)), 1e-9)
    with pytest.raises(MeshError, match="polygon 5 has zero area"):
        check_polygon(5, np.zeros((5, 3)), 1e-9)
    with pytest.raises(MeshError, match=r"polygon 1 has shape \(3, 2\)"):
        check_polygon(1, np.zeros((3, 2)), 1e-9)
    with pytest.raises(MeshError, match="polygon 2 has non-finite coordinates"):
        check_polygon(2, [[0, 0, 0], [1, 0, np.inf], [0, 1, 0]], 1e-9)
    warped = np.array(square, float)
    warped[2, 2] = 0.1
    with pytest.raises(MeshError,
                       match="polygon 3 is not planar: a corner is 0.0249 off its plane"):
        check_polygon(3, warped, 1e-9)
    assert check_polygon(3, warped, 0.1).shape == (4, 3)   # within a looser tolerance


def test_topology_of_two_triangles_sharing_an_edge():
    corners = np.array([[0, 1, 2, -1], [0, 2, 3, -1]])
    assert np.array_equal(polygon_edges(corners), [[0, 1], [1, 2], [2, 0], [0, 2], [2, 3], [3, 0]])
    offsets, polygons = vertex_polygons(corners, 5)
    assert np.array_equal(offsets, [0, 2, 3, 5, 6, 6])
    assert np.array_equal(polygons, [0, 1, 0, 0, 1, 1])
    assert np.array_equal(open_edges(corners), [[0, 1], [0, 3], [1, 2], [2, 3]])
    assert np.array_equal(open_edges(corners, include=np.array([True, False])),
                          [[0, 1], [0, 2], [1, 2]])
    # the shared edge is open when both triangles run along it the same way (one is flipped)
    assert [0, 2] in open_edges(np.array([[0, 1, 2, -1], [0, 3, 2, -1]])).tolist()
    # a tetrahedron, outward, is closed
    tetra = np.array([[0, 2, 1, -1], [0, 1, 3, -1], [1, 2, 3, -1], [0, 3, 2, -1]])
    assert open_edges(tetra).shape == (0, 2)
