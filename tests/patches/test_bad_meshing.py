"""make_patches refuses at once, naming the culprit and the fix, what it could not mesh: thin
features and tiny patch sizes (bounded before meshing by MAX_PATCHES and MAX_CHAIN_PIECES),
and parameters that are not numbers in range."""
import dataclasses
import re
import textwrap

import build123d as bd
import numpy as np
import pytest

from prosim import MeshError, load_scene, make_patches
from prosim.patches import budget, meshing
from prosim.scene import Body, Sheet
from tests.helpers import RED, box_room

NAN, INF = float("nan"), float("inf")


def slab(thickness, name="slab"):
    """A 1 x 1 plate of the given thickness floating in the middle of a 2 m room."""
    return box_room([Body(bd.Pos(0, 0, 1) * bd.Box(1, 1, thickness), RED, name)]).build()


def sunk(height):
    """A 1 m cube sunk into the floor, all but ``height`` of it."""
    return box_room([Body(bd.Pos(0, 0, height - 0.5) * bd.Box(1, 1, 1), RED, "sunk")]).build()


def rod(width):
    """A rod 1.5 long with a square ``width`` x ``width`` section."""
    return box_room([Body(bd.Pos(0, 0, 1) * bd.Box(1.5, width, width), RED, "wire")]).build()


def ribbon(width):
    """A sheet 1.9 long and ``width`` wide, in the air."""
    face = bd.Face(bd.Wire.make_polygon([(-0.95, 0, 0.8), (0.95, 0, 0.8), (0.95, width, 0.8),
                                         (-0.95, width, 0.8)], close=True))
    return box_room([Sheet(face, RED, "ribbon")]).build()


def furnace():
    return load_scene("furnace")


def non_finite():
    scene = furnace()
    vertices = np.array(scene.vertices)
    vertices[3, 1] = NAN
    return dataclasses.replace(scene, vertices=vertices)


# (id, scene, make_patches keywords, what the message must say)
THIN = [
    ("slab 1e-6", lambda: slab(1e-6), {},
     r"about 2\.2\de\+11 patches, more than MAX_PATCHES = 1,000,000.*the 1 x 1e-06 face of solid "
     r"'slab' \(material 'red'\) is a strip only 1e-06 wide.*at least 0\.00048 thick"),
    ("slab 1e-5", lambda: slab(1e-5), {},
     r"about 2\.22e\+09 patches.*MAX_PATCHES = 1,000,000.*'slab'.*strip only 1e-05 wide"
     r".*the 1 x 1 face of solid 'slab'.*at least 0\.00048 thick"),
    ("slab 1e-4", lambda: slab(1e-4), {},
     r"about 2\.22e\+07 patches.*'slab'.*strip only 0\.0001 wide.*at least 0\.00048 thick"),
    ("slab 3e-4", lambda: slab(3e-4), {},
     r"about 2\.48e\+06 patches.*'slab'.*strip only 0\.0003 wide.*at least 0\.00048 thick"),
    ("slab 1e-5, no quads", lambda: slab(1e-5), {"quads": False},
     r"about 1\.6\d*e\+06 patches.*'slab'.*strip only 1e-05 wide.*at least 1\.7e-05 thick"),
    ("slab 1e-4, finer max_edge", lambda: slab(1e-4), {"max_edge": 0.05},
     r"make_patches\(max_edge=0\.05\).*'slab'.*strip only 0\.0001 wide.*at least 0\.00048 thick"),
    ("cube sunk to 1e-6 above the floor", lambda: sunk(1e-6), {},
     r"about 1\.11e\+11 patches.*the 1 x 1e-06 face of solid 'sunk'.*strip only 1e-06 wide"
     r".*the 1 x 1 face of solid 'sunk'.*at least 0\.00034 thick"),
    ("rod 3e-6 thick", lambda: rod(3e-6), {},
     r"cut an edge 1\.5 long into 166,667 pieces, more than MAX_CHAIN_PIECES = 100,000.*"
     r"the 1\.5 x 3e-06 face of solid 'wire'.*at least 5e-06 thick"),
    ("rod 2e-6 thick: its ends are specks", lambda: rod(2e-6), {},
     r"solid 'wire' \(material 'red'\) has faces too small for their planes to be told apart"
     r".*near \[0\.0, 0\.0, 1\.0\]; make that feature at least 4e-06 thick"),
    ("sheet ribbon 2e-6 wide", lambda: ribbon(2e-6), {},
     r"cut an edge 1\.9 long into 316,667 pieces, more than MAX_CHAIN_PIECES = 100,000.*"
     r"the 1\.9 x 2e-06 face of sheet 'ribbon'.*at least 6\.4e-06 wide"),
    ("sheet ribbon 5e-6 wide", lambda: ribbon(5e-6), {},
     r"126,667 pieces.*MAX_CHAIN_PIECES.*sheet 'ribbon'.*strip only 5e-06 wide"),
    ("max_edge 1.5e-4 in a 1 m box", furnace, {"max_edge": 1.5e-4},
     r"make_patches\(max_edge=0\.00015\) would make about 2\.67e\+08 patches, more than "
     r"MAX_PATCHES = 1,000,000.*the 1 x 1 face of solid 'furnace' \(material 'furnace'\)\. "
     r"Give a max_edge of at least 0\.0025"),
    ("max_edge 1.5e-4 and a 1e-6 slab", lambda: slab(1e-6), {"max_edge": 2.1e-4},
     r"about 2\.2\de\+11 patches.*Give a max_edge of at least 0\.006, and make the features at "
     r"least 0\.0017 thick \(the thinnest, the 1 x 1e-06 face of solid 'slab'"),
    ("max_edge 1e-5 in a 1 m box", furnace, {"max_edge": 1e-5},
     r"max_edge 1e-05 is 100000 times smaller than the scene \(1 across\)"),
]

BAD_VALUES = [
    ("max_edge nan", {"max_edge": NAN}, r"max_edge is nan; give a positive patch size"),
    ("max_edge inf", {"max_edge": INF}, r"max_edge is inf; give a positive patch size"),
    ("max_edge 0", {"max_edge": 0}, r"max_edge is 0\.0; give a positive patch size"),
    ("max_edge negative", {"max_edge": -0.1}, r"max_edge is -0\.1; give a positive patch size"),
    ("max_edge string", {"max_edge": "0.1"}, r"max_edge is '0\.1' \(a str\); give a positive"),
    ("max_edge bool", {"max_edge": True}, r"max_edge is True \(a bool\)"),
    ("max_edge list", {"max_edge": [0.1]}, r"max_edge is \[0\.1\] \(a list\)"),
    ("min_angle nan", {"min_angle": NAN}, r"min_angle is nan; give an angle in \(0, 33\]"),
    ("min_angle inf", {"min_angle": INF}, r"min_angle is inf; give an angle in \(0, 33\]"),
    ("min_angle 0", {"min_angle": 0}, r"min_angle is 0\.0; give an angle in \(0, 33\]"),
    ("min_angle negative", {"min_angle": -20}, r"min_angle is -20\.0; give an angle"),
    ("min_angle 40", {"min_angle": 40}, r"min_angle is 40\.0; .*at most 33"),
    ("min_angle string", {"min_angle": "20"}, r"min_angle is '20' \(a str\); give an angle"),
    ("min_angle None", {"min_angle": None}, r"min_angle is None \(a NoneType\)"),
]


@pytest.mark.filterwarnings("ignore:invalid value encountered in divide")  # find_regions, specks
@pytest.mark.parametrize("make_scene, kwargs, message", [c[1:] for c in THIN],
                         ids=[c[0] for c in THIN])
def test_thin_features_and_tiny_patches_are_refused_before_meshing(make_scene, kwargs, message):
    scene = make_scene()
    with pytest.raises(MeshError, match=message):
        make_patches(scene, **kwargs)


@pytest.mark.parametrize("kwargs, message", [c[1:] for c in BAD_VALUES],
                         ids=[c[0] for c in BAD_VALUES])
def test_bad_parameters_are_refused_clearly(kwargs, message):
    with pytest.raises(MeshError, match=message):
        make_patches(furnace(), **kwargs)


def test_a_scene_with_non_finite_vertices_is_refused():
    with pytest.raises(MeshError, match=r"'furnace' has 1 vertices that are not finite"):
        make_patches(non_finite())


def test_the_thin_box_of_the_issue_fails_at_once(tmp_path):
    path = tmp_path / "thin.toml"
    path.write_text(textwrap.dedent("""\
        # thin box
        [materials.white]
        reflectance = 0.5
        [materials.light]
        reflectance = 0.5
        emission = 5
        [enclosure]
        material = "white"
        box = [2, 2, 2]
        [[objects]]
        material = "light"
        box = [1, 1, 1e-6]
        """))
    scene = load_scene(path)
    with pytest.raises(MeshError, match=r"MAX_PATCHES = 1,000,000.*strip only 1e-06 wide.*"
                                        r"\(material 'light'\).*at least 0\.00048 thick"):
        make_patches(scene)


def _thickness(message: str) -> float:
    return float(re.search(r"at least ([0-9.e+-]+) thick", message).group(1))


def test_a_feature_just_thick_enough_still_meshes(monkeypatch):
    # a smaller bound than MAX_PATCHES, so that what it lets through meshes in a moment
    monkeypatch.setattr(meshing, "MAX_PATCHES", 20_000)
    monkeypatch.setattr(budget, "MAX_PATCHES", 20_000)
    with pytest.raises(MeshError, match="MAX_PATCHES = 20,000") as refused:
        make_patches(slab(1e-4))
    enough = _thickness(str(refused.value))
    patches = make_patches(slab(enough))
    assert 10_000 < patches.n <= 20_000
    assert patches.is_closed
    # a little thinner than that is refused again, with the same advice
    with pytest.raises(MeshError, match=f"at least {enough:.2g} thick"):
        make_patches(slab(enough * 0.97))


def test_thin_but_reasonable_features_mesh_as_before():
    # a 2 mm shelf and a 0.1 mm wire: fine strips, far below the bounds
    assert make_patches(slab(2e-3), max_edge=0.5).n < 200_000
    assert make_patches(rod(1e-4)).n < 30_000
