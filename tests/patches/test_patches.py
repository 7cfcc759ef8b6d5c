"""Patches: closed, conforming, well shaped, exact areas; from_polygons; conversions."""
import numpy as np
import pytest
from build123d import Box, Pos

from prosim import Material, MeshError, Patches, make_patches
from prosim.patches import find_regions
from prosim.scene import Body
from tests.helpers import RED, area_of, box_room


def test_box_room_patches_are_closed_quads_with_exact_area():
    scene = box_room(size=2).build()
    patches = make_patches(scene, max_edge=0.25)
    patches.check_closed()
    assert patches.areas.sum() == pytest.approx(scene.triangle_areas.sum(), rel=1e-12)
    q = patches.quality()
    assert q["max_quad_aspect"] <= 4 and (q["triangles"] == 0 or q["min_triangle_angle"] >= 20)
    # the four walls and the floor are plain rectangles: structured grids of quads
    white = patches.material == [m.name for m in patches.materials].index("white")
    rectangles = white & (patches.centroids[:, 2] < 2 - 1e-9)
    assert patches.is_quad[rectangles].all()


def test_neighbouring_regions_share_vertices():
    scene = box_room([Body(Pos(0.3, 0.2, 0.3) * Box(0.6, 0.5, 0.6), RED, "box")], size=2).build()
    patches = make_patches(scene, max_edge=0.2)
    patches.check_closed()  # every edge matched by one opposite edge: no T-vertices anywhere
    offsets, adjacent = patches.vertex_patches()
    counts = np.diff(offsets)
    assert counts.min() >= 3  # every vertex on a closed surface touches at least 3 patches
    assert set(adjacent.tolist()) == set(range(patches.n))


def test_patch_records_are_consistent():
    scene = box_room([Body(Pos(0, 0, 0.3) * Box(0.6, 0.5, 0.6), RED, "box")], size=2).build()
    patches = make_patches(scene, max_edge=0.3)
    assert np.allclose(np.linalg.norm(patches.normals, axis=1), 1)
    for name in ("white", "red", "light"):
        assert area_of(patches, name) == pytest.approx(area_of(scene, name), rel=1e-9)
    assert np.all(patches.source_face >= 0)
    # each patch's source face belongs to a solid of its material's owner
    names = [scene.solid_names[scene.face_solid[f]] for f in patches.source_face]
    red = patches.material == [m.name for m in patches.materials].index("red")
    assert {n for n, r in zip(names, red) if r} == {"box"}
    # centroids lie in their patch's plane, inside the bounding box of its corners
    for i in range(0, patches.n, 37):
        c = patches.corners[i][patches.corners[i] >= 0]
        p = patches.vertices[c]
        assert abs((patches.centroids[i] - p[0]) @ patches.normals[i]) < 1e-12
        assert np.all(patches.centroids[i] >= p.min(0) - 1e-12)
    with pytest.raises(ValueError):
        patches.areas[0] = 1.0  # records are frozen


def test_coplanar_faces_of_one_material_merge_into_one_region():
    a = Body(Pos(-0.3, 0, 0.25) * Box(0.6, 0.4, 0.5), RED, "a")
    b = Body(Pos(0.3, 0, 0.25) * Box(0.6, 0.4, 0.5), RED, "b")  # flush side by side: one block
    scene = box_room([a, b], size=2).build()
    patches = make_patches(scene, max_edge=0.2)
    red = patches.material == [m.name for m in patches.materials].index("red")
    # 1.2 x 0.4 x 0.5 block: top, front, back, left, right = 5 regions
    assert len(np.unique(patches.region[red])) == 5


def test_regions_are_numbered_by_their_first_triangle():
    a = Body(Pos(-0.3, 0, 0.25) * Box(0.6, 0.4, 0.5), RED, "a")
    b = Body(Pos(0.3, 0, 0.25) * Box(0.6, 0.4, 0.5), RED, "b")
    scene = box_room([a, b], size=2).build()
    regions, _, triangle_region = find_regions(scene)
    first = [int(r.triangles[0]) for r in regions]
    assert first == sorted(first) and [r.index for r in regions] == list(range(len(regions)))
    # every triangle is in the region it is listed in, and regions do not span materials
    for r in regions:
        assert np.all(triangle_region[r.triangles] == r.index)
        assert np.all(scene.triangle_material[r.triangles] == r.material)


def test_wall_with_a_window_is_one_region_with_a_hole():
    glass = Material("window", reflectance=(0.1, 0.1, 0.1), emission=(1, 1, 1))
    window = Body(Pos(0, 1.0, 1.0) * Box(0.8, 0.1, 0.6), glass, "window")  # through the wall y = 1
    scene = box_room([window], size=2, light=False).build()
    patches = make_patches(scene, max_edge=0.25)
    patches.check_closed()
    on_wall = (np.abs(patches.centroids[:, 1] - 1.0) < 1e-9) & \
        (patches.material == [m.name for m in patches.materials].index("white"))
    assert len(np.unique(patches.region[on_wall])) == 1
    assert patches.areas[on_wall].sum() == pytest.approx(4 - 0.48, rel=1e-12)


def test_from_polygons_shares_vertices_and_checks_input():
    white = Material("w", reflectance=0.5)
    square = [np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float),
              np.array([[1, 0, 0], [1, 0, 1], [1, 1, 1], [1, 1, 0]], float),
              np.array([[0, 0, 0], [0, 0, 1], [1, 0, 1]], float)]
    patches = Patches.from_polygons(square, white)
    assert patches.n == 3 and len(patches.vertices) == 7
    assert np.allclose(patches.normals[0], [0, 0, 1])
    assert np.allclose(patches.normals[1], [-1, 0, 0])
    assert np.allclose(patches.areas, [1, 1, 0.5])
    assert patches.to_trimesh().faces.shape == (5, 3)
    assert patches.to_pyvista().n_cells == 3
    with pytest.raises(MeshError, match="not planar"):
        Patches.from_polygons([np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0.2], [0, 1, 0]])], white)
    with pytest.raises(MeshError, match="zero area"):
        Patches.from_polygons([np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]])], white)
    with pytest.raises(MeshError, match="one material per polygon"):
        Patches.from_polygons(square, [white])
    with pytest.raises(MeshError, match="non-finite"):
        Patches.from_polygons([np.array([[0, 0, 0], [1, 0, 0], [np.nan, 1, 0]])], white)


def test_open_patch_set_is_reported_with_a_location():
    white = Material("w", reflectance=0.5)
    patches = Patches.from_polygons([np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)], white)
    assert not patches.is_closed
    with pytest.raises(MeshError, match="not closed: 4 patch edges"):
        patches.check_closed()


def test_bad_patch_size_is_a_clear_error():
    scene = box_room().build()
    for bad in (0, -1, float("nan")):
        with pytest.raises(MeshError, match="max_edge"):
            make_patches(scene, max_edge=bad)
