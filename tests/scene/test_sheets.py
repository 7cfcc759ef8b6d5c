"""Thin two-sided sheets: two patches per facet, in the air, imprinted where they stand."""
import build123d as bd
import numpy as np
import pytest

from prosim import Material, load_scene, make_patches
from prosim.errors import SceneError
from prosim.scene import Body, Environment, Sheet

WHITE = Material("white", reflectance=(0.5, 0.5, 0.5))
LAMP = Material("lamp", emission=(1, 1, 1))
GLASS = Material("glass", reflectance=(0.2, 0.2, 0.2), transmittance=(0.5, 0.5, 0.5))


def _room(*objects):
    room = Body(bd.Pos(0, 0, 1) * bd.Box(2, 2, 2), WHITE, "room")
    lamp = Body(bd.Pos(0.5, 0.5, 1.95) * bd.Box(0.4, 0.4, 0.1), LAMP, "lamp")
    return Environment(enclosure=room, objects=[lamp, *objects], name="sheets").build()


def _square(x0, y0, x1, y1, z):
    return bd.Face(bd.Wire.make_polygon([(x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)],
                                        close=True))


def test_every_sheet_facet_is_two_patches_back_to_back():
    patches = make_patches(load_scene("hollow_pyramid"), max_edge=0.3)
    sides = np.flatnonzero(patches.twin >= 0)
    twin = patches.twin[sides]
    assert np.all(twin != sides)
    assert len(sides) > 0 and np.array_equal(patches.twin[twin], sides)
    assert np.allclose(patches.normals[twin], -patches.normals[sides])
    assert np.allclose(patches.areas[twin], patches.areas[sides], rtol=1e-12)
    assert np.allclose(patches.centroids[twin], patches.centroids[sides], atol=1e-12)
    # each side has vertices of its own, so shading one never mixes in the other
    front = sides[sides < twin]
    shared = set(patches.corners[front].ravel()) & set(patches.corners[patches.twin[front]].ravel())
    assert shared <= {-1}
    assert patches.is_closed           # the air's own boundary is closed; sheets close on themselves


def test_the_floor_is_imprinted_where_the_pyramid_stands():
    patches = make_patches(load_scene("hollow_pyramid"), max_edge=0.3)
    floor = np.flatnonzero((np.abs(patches.normals[:, 2] - 1) < 1e-12)
                           & (np.abs(patches.centroids[:, 2]) < 1e-12))
    polygons = patches.polygons(floor)                        # (f, 4, 3)
    inside = np.all(np.abs(polygons[..., :2]) <= 0.5 + 1e-9, axis=(1, 2))
    outside = np.any(np.abs(polygons[..., :2]) >= 0.5 - 1e-9, axis=2).all(axis=1)
    # no floor patch lies on both sides of the base square (the sheet's footprint)
    assert np.all(inside | outside)
    assert patches.areas[floor[inside]].sum() == pytest.approx(1.0 - 0.4 * 0.4, rel=1e-9)


def test_a_sheet_in_the_middle_of_a_room():
    scene = _room(Sheet(_square(-0.5, -0.5, 0.5, 0.5, 0.8), GLASS, "table top"))
    assert scene.triangle_sheet.sum() == 2
    patches = make_patches(scene, max_edge=0.25)
    assert (patches.twin >= 0).sum() == 2 * 16


@pytest.mark.parametrize("face, words", [
    (_square(-0.5, -0.5, 1.5, 0.5, 0.8), "not in the air"),          # through a wall
    (_square(-1.0, -1.0, 1.0, 1.0, 0.0), "not in the air"),          # on the floor
    (_square(0.4, 0.4, 0.6, 0.6, 1.95), "not in the air"),           # inside the lamp
])
def test_a_sheet_out_of_the_air_is_refused(face, words):
    with pytest.raises(SceneError, match=words):
        _room(Sheet(face, GLASS, "pane"))


def test_a_solid_is_not_a_sheet():
    with pytest.raises(SceneError, match="is a solid"):
        Sheet(bd.Box(1, 1, 1), GLASS, "box")
    with pytest.raises(SceneError, match="not a build123d face"):
        Sheet("glass", GLASS, "pane")


def test_a_sheet_across_the_whole_room_is_in_the_air():
    # its corners lie on the room's edges, where the winding number is 1/4 up to rounding
    pane = bd.Face(bd.Wire.make_polygon([(0.2, -1, 0), (0.2, 1, 0), (0.2, 1, 2), (0.2, -1, 2)],
                                        close=True))
    scene = _room(Sheet(pane, GLASS, "partition"))
    assert scene.triangle_sheet.sum() == 2
