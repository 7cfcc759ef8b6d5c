"""Booleans keep materials, contacts leave nothing hidden, normals point into the air."""
import numpy as np
import pytest
from build123d import Axis, Box, Pos, Sphere

from prosim.scene import Body, Environment, Material, difference, intersection, union
from tests.helpers import LIGHT, RED, WHITE, area_of, box_room

BLUE = Material("blue", reflectance=(0.1, 0.1, 0.7))


def test_union_keeps_each_primitive_material():
    a = Body(Pos(-0.25, 0, 0.5) * Box(1, 1, 1), RED, "a")        # [-0.75, 0.25] x [-.5, .5] x [0, 1]
    b = Body(Pos(0.25, 0, 0.4) * Box(1, 0.8, 0.8), BLUE, "b")    # [-0.25, 0.75] x [-.4, .4] x [0, .8]
    scene = box_room([union(a, b)], size=3).build()
    # a's surface outside b, less its bottom on the floor and the part of its right face in b
    assert area_of(scene, "red") == pytest.approx(1 + 2 + 1 + (1 - 0.64), rel=1e-9)
    # b's surface outside a: front, back, top and right of x in [0.25, 0.75]
    assert area_of(scene, "blue") == pytest.approx(0.8 + 0.4 + 0.64, rel=1e-9)


def test_difference_cut_faces_take_the_tool_material():
    block = Body(Pos(0, 0, 0.5) * Box(1, 1, 1), RED, "block")
    tool = Body(Pos(0, 0, 1.0) * Box(0.4, 0.4, 0.4), BLUE, "tool")  # a pocket in the top
    scene = box_room([difference(block, tool)], size=3).build()
    # pocket: 4 walls 0.4 x 0.2 and a floor 0.4 x 0.4, all on the tool's surface
    assert area_of(scene, "blue") == pytest.approx(4 * 0.4 * 0.2 + 0.16, rel=1e-9)
    assert area_of(scene, "red") == pytest.approx(4 * 1 + 1 - 0.16, rel=1e-9)


def test_intersection_keeps_the_material_of_the_surface_it_lies_on():
    a = Body(Pos(0, 0, 0.5) * Box(1, 1, 1), RED, "a")            # [-.5, .5]^2 x [0, 1]
    b = Body(Pos(0.5, 0, 0.5) * Box(1, 0.8, 0.8), BLUE, "b")     # [0, 1] x [-.4, .4] x [.1, .9]
    scene = box_room([intersection(a, b)], size=3).build()
    # the result [0, .5] x [-.4, .4] x [.1, .9]: its face x = 0.5 lies on a, all others on b
    assert area_of(scene, "red") == pytest.approx(0.64, rel=1e-9)
    assert area_of(scene, "blue") == pytest.approx(0.64 + 2 * 0.4 + 2 * 0.4, rel=1e-9)


def test_contact_removes_the_footprint_from_both_surfaces():
    table = Body(Pos(0, 0, 0.25) * Box(0.5, 0.5, 0.5), RED, "box on the floor")
    lamp = Body(Pos(0, 0, 0.6) * Box(0.2, 0.2, 0.2), BLUE, "box on the box")
    scene = box_room([table, lamp], size=2).build()
    assert area_of(scene, "red") == pytest.approx(4 * 0.5 * 0.5 + 0.25 - 0.04, rel=1e-9)
    assert area_of(scene, "blue") == pytest.approx(4 * 0.04 + 0.04, rel=1e-9)
    room = 6 * 4 - 0.25 - 0.16  # floor footprint and the lamp's ceiling footprint are gone
    assert area_of(scene, "white") == pytest.approx(room, rel=1e-9)


def test_paint_gives_selected_faces_another_material():
    box = Pos(0, 0, 1) * Box(2, 2, 2)
    room = Body(box, WHITE, "room").paint(box.faces().sort_by(Axis.Z)[0], RED)
    lamp = Body(Pos(0, 0, 1.99) * Box(0.4, 0.4, 0.04), LIGHT, "lamp")
    scene = Environment(enclosure=room, objects=[lamp]).build()
    assert area_of(scene, "red") == pytest.approx(4.0, rel=1e-12)


def test_normals_point_into_the_air():
    ball = Body(Pos(0, 0, 1) * Sphere(0.3), RED, "ball")
    scene = box_room([ball], size=2).build()
    v = scene.vertices[scene.triangles]
    n = np.cross(v[:, 1] - v[:, 0], v[:, 2] - v[:, 0])
    centre = v.mean(axis=1)
    red = scene.triangle_material == scene.material_index("red")
    # on the ball the normals point away from its centre, on the room towards its inside
    assert np.all(np.einsum("ij,ij->i", n[red], centre[red] - [0, 0, 1]) > 0)
    white = scene.triangle_material == scene.material_index("white")
    assert np.all(np.einsum("ij,ij->i", n[white], [0, 0, 1] - centre[white]) > 0)
