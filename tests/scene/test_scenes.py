"""Every scene loads, meshes into a closed environment, and the TOML format matches Python."""
import numpy as np
import pytest

from prosim import load_scene, make_patches
from prosim.scene.loader import available_scenes
from tests.helpers import area_of

SCENES = sorted(available_scenes())


@pytest.mark.parametrize("name", SCENES)
def test_scene_loads_meshes_and_is_closed(name):
    scene = load_scene(name)
    patches = make_patches(scene)
    patches.check_closed()
    # a sheet's facets become two patches each, one per side
    sheet = scene.triangle_areas[scene.triangle_sheet].sum()
    assert patches.areas.sum() == pytest.approx(scene.triangle_areas.sum() + sheet, rel=1e-9)
    assert any(m.is_emitter for m in patches.materials)
    q = patches.quality()
    assert q["max_quad_aspect"] <= 4.0


@pytest.mark.parametrize("name", SCENES)
def test_scenes_meet_the_quality_floor(name):
    q = make_patches(load_scene(name)).quality()
    # Triangle guarantees 20 degrees in exact arithmetic; allow for rounding
    assert q["triangles"] == 0 or q["min_triangle_angle"] >= 20.0 - 1e-9
    assert q["max_quad_aspect"] <= 4.0


def test_cornell_box_has_the_published_dimensions():
    scene = load_scene("cornell_box")
    lo, hi = scene.bounds
    assert np.allclose(hi - lo, [0.556, 0.5592, 0.5488], atol=1e-9)
    # red and green walls: the published side walls, less nothing (the blocks do not touch them)
    assert area_of(scene, "red") == pytest.approx(0.5592 * 0.5488, rel=1e-9)
    assert area_of(scene, "green") == pytest.approx(0.5592 * 0.5488, rel=1e-9)


def test_furnace_is_one_material_everywhere():
    scene = load_scene("furnace", reflectance=0.9)
    assert len(scene.materials) == 1 and scene.materials[0].reflectance == (0.9, 0.9, 0.9)
    assert scene.triangle_areas.sum() == pytest.approx(6.0, rel=1e-12)


def test_hollow_pyramid_cavity_is_a_separate_closed_air_pocket():
    patches = make_patches(load_scene("hollow_pyramid", wall=0.02))
    assert np.all(patches.twin == -1)
    glass = patches.material == [m.name for m in patches.materials].index("frosted glass")
    # inner and outer walls: normals pointing both up-and-out and up-and-in / down
    up = patches.normals[glass, 2]
    assert (up > 0).any() and (up < 0).any()


def test_room_evening_differs_from_room():
    a, b = load_scene("room"), load_scene("room_evening")
    assert {m.name for m in a.materials} != {m.name for m in b.materials}
    assert not np.allclose(a.bounds, b.bounds) or len(a.vertices) != len(b.vertices) or \
        not np.allclose(np.sort(a.vertices, axis=0), np.sort(b.vertices, axis=0))


def test_parameters_reach_the_script():
    small, large = load_scene("cube_in_cube", size=1.5), load_scene("cube_in_cube")
    assert np.ptp(small.vertices, axis=0).max() == pytest.approx(1.5)
    assert np.ptp(large.vertices, axis=0).max() == pytest.approx(2.0)
    assert small.parameters["size"] == 1.5


def test_toml_scene_matches_the_same_scene_in_python(tmp_path):
    toml = load_scene("lamp_room")
    assert toml.parameters["height"] == 2.5
    taller = load_scene("lamp_room", height=3.0)
    assert np.ptp(taller.vertices[:, 2]) == pytest.approx(3.0)
    # red box 1 x 0.6 x 0.8 on the floor with a cylindrical hole r = 0.2 through it (white walls)
    script = tmp_path / "same.py"
    script.write_text('''
from build123d import Box, Cylinder, Pos
from prosim.scene import Body, Environment, Material, difference
W = Material("white", reflectance=(0.7, 0.7, 0.7))
R = Material("red", reflectance=(0.7, 0.15, 0.1))
L = Material("light", reflectance=(0.8, 0.8, 0.8), emission=(10, 10, 9))
def scene():
    room = Body(Pos(0, 0, 1.25) * Box(4, 4, 2.5), W)
    box = difference(Body(Pos(0.3, 0.4, 0.4) * Box(1, 0.6, 0.8), R),
                     Body(Pos(0.3, 0.4, 0.8) * Cylinder(0.2, 1.0), W))
    lamp = Body(Pos(0, 0, 2.49) * Box(0.6, 0.6, 0.04), L)
    return Environment(enclosure=room, objects=[box, lamp], tolerance=0.02)
''')
    python = load_scene(script)
    for name in ("white", "red", "light"):
        assert area_of(toml, name) == pytest.approx(area_of(python, name), rel=1e-12)
    assert toml.camera.fov == 70 and toml.camera.eye == (-0.5, -1.9, 1.3)
