"""Cameras and pictures at the door: a camera that cannot see, a size VTK cannot make (it
aborts the whole process, or makes 300 x 300 of a zero), and every other bad drawing knob
is a clear error before pyvista is asked anything."""
import math

import numpy as np
import pytest

import prosim
from prosim import Camera, Material, Patches, RenderError, SceneError
from prosim.render import render
from prosim.render.animate import orbit_cameras, path_cameras, write
from prosim.render.tonemap import tone_map
from tests.formfactors.cases import unit_cube

GOOD = {"eye": (0.5, 0.1, 0.5), "target": (0.5, 0.9, 0.5), "up": (0, 0, 1), "fov": 60}

CAMERAS = [
    ("eye is target", {"target": GOOD["eye"]}, "eye and target are the same point"),
    ("up along the view", {"up": (0, 1, 0)}, r"camera up \(0.0, 1.0, 0.0\) is along the view"),
    ("up against the view", {"up": (0, -3, 0)}, "is along the view"),
    ("up nearly along the view", {"up": (0, 1, 1e-9)}, "is along the view"),
    ("up zero", {"up": (0, 0, 0)}, r"camera up is \(0, 0, 0\)"),
    ("up nan", {"up": (0, math.nan, 1)}, "camera up must be three finite numbers"),
    ("up two numbers", {"up": (0, 1)}, "camera up must be three finite numbers"),
    ("eye nan", {"eye": (math.nan, 0, 0)}, "camera eye must be three finite numbers"),
    ("eye inf", {"eye": (0, math.inf, 0)}, "camera eye must be three finite numbers"),
    ("eye a string", {"eye": "front"}, "camera eye must be three finite numbers"),
    ("eye four numbers", {"eye": (0, 0, 0, 1)}, "camera eye must be three finite numbers"),
    ("target -inf", {"target": (0, 0, -math.inf)}, "camera target must be three finite"),
    ("target None", {"target": None}, "camera target must be three finite numbers"),
    ("fov 0", {"fov": 0}, "camera fov is 0 degrees"),
    ("fov 180", {"fov": 180}, "camera fov is 180 degrees"),
    ("fov negative", {"fov": -40}, "camera fov is -40 degrees"),
    ("fov nan", {"fov": math.nan}, "camera fov is nan degrees"),
    ("fov inf", {"fov": math.inf}, "camera fov is inf degrees"),
    ("fov a string", {"fov": "wide"}, "camera fov is 'wide' degrees"),
    ("fov True", {"fov": True}, "camera fov is True degrees"),
]


@pytest.mark.parametrize("case, change, match", CAMERAS, ids=[c[0] for c in CAMERAS])
def test_a_camera_that_cannot_see_is_refused(case, change, match):
    with pytest.raises(SceneError, match=match):
        Camera(**{**GOOD, **change})


@pytest.fixture(scope="module")
def solution():
    lamp = Material("lamp", reflectance=(0.5, 0.5, 0.5), emission=(1, 1, 1))
    cube = unit_cube(2)
    patches = Patches.from_corners(cube.vertices, cube.corners, np.zeros(cube.n, int), [lamp])
    return prosim.solve(patches, prosim.form_factors(patches, "analytic"), "direct")


PICTURES = [
    ("size zero", {"size": (0, 0)}, "picture width is 0"),
    ("size too small", {"size": (8, 600)}, "picture width is 8; give a whole number of pixels "
                                           "from 16 to 8192"),
    ("width too large", {"size": (100_000, 600)}, "picture width is 100000"),
    ("height too large", {"size": (800, 10 ** 6)}, "picture height is 1000000"),
    ("negative height", {"size": (800, -600)}, "picture height is -600"),
    ("fractional width", {"size": (800.5, 600)}, "picture width is 800.5"),
    ("nan width", {"size": (math.nan, 600)}, "picture width is nan"),
    ("size one number", {"size": (800,)}, r"size is \(800,\); give \(width, height\)"),
    ("size three numbers", {"size": (800, 600, 3)}, r"size is \(800, 600, 3\)"),
    ("size a string", {"size": "800x600"}, "size is '800x600'"),
    ("size None", {"size": None}, "size is None"),
    ("size booleans", {"size": (True, 600)}, "picture width is True"),
    ("subdivisions 0", {"subdivisions": 0}, "subdivisions is 0; give a whole number from 1"),
    ("subdivisions too many", {"subdivisions": 1000}, "subdivisions is 1000"),
    ("subdivisions fractional", {"subdivisions": 2.5}, "subdivisions is 2.5"),
    ("subdivisions nan", {"subdivisions": math.nan}, "subdivisions is nan"),
    ("subdivisions True", {"subdivisions": True}, "subdivisions is True"),
    ("shading unknown", {"shading": "phong"}, "shading is 'phong'; one of gouraud, flat"),
    ("quantity unknown", {"quantity": "luminance"}, "quantity is 'luminance'"),
    ("quantity of the wrong length", {"quantity": np.ones(5)}, "must be 24 finite values"),
    ("quantity with nan", {"quantity": np.full(24, np.nan)}, "must be 24 finite values"),
    ("exposure zero", {"exposure": 0}, "exposure is 0; give a positive number"),
    ("exposure negative", {"exposure": -2.0}, "exposure is -2.0"),
    ("exposure nan", {"exposure": math.nan}, "exposure is nan"),
    ("camera not a Camera", {"camera": (0, 0, 0)}, r"camera 0 is \(0, 0, 0\), not a prosim Camera"),
    ("camera a dict", {"camera": GOOD}, "not a prosim Camera"),
]


@pytest.mark.parametrize("case, options, match", PICTURES, ids=[c[0] for c in PICTURES])
def test_a_picture_that_cannot_be_drawn_is_refused_before_drawing(solution, case, options, match):
    with pytest.raises(RenderError, match=match):
        render(solution, **options)


ANIMATIONS = [
    ("orbit of no frames", lambda c: orbit_cameras(c, 0), "frames is 0; give a whole number"),
    ("orbit of a million frames", lambda c: orbit_cameras(c, 10 ** 6), "frames is 1000000"),
    ("orbit of fractional frames", lambda c: orbit_cameras(c, 2.5), "frames is 2.5"),
    ("orbit through nan degrees", lambda c: orbit_cameras(c, 10, math.nan), "degrees is nan"),
    ("orbit of no camera", lambda c: orbit_cameras(None, 10), "orbit's camera is None"),
    ("path of one waypoint", lambda c: path_cameras([c], 10), "at least two waypoint"),
    ("path of one frame", lambda c: path_cameras([c, c], 1),
     "frames is 1; give a whole number from 2"),
    ("path of True frames", lambda c: path_cameras([c, c], True), "frames is True"),
    ("write an avi", lambda c: write([], "movie.avi"), r"movie.avi: animations are written as"),
    ("write at fps 0", lambda c: write([], "movie.gif", fps=0), "fps is 0"),
    ("write at fps nan", lambda c: write([], "movie.gif", fps=math.nan), "fps is nan"),
    ("write at fps 10 000", lambda c: write([], "movie.gif", fps=10_000), "fps is 10000"),
    ("tone map at inf", lambda c: tone_map(np.ones((2, 3)), math.inf), "exposure is inf"),
]


@pytest.mark.parametrize("case, make, match", ANIMATIONS, ids=[c[0] for c in ANIMATIONS])
def test_a_bad_animation_is_refused(case, make, match):
    with pytest.raises(RenderError, match=match):
        make(Camera(**GOOD))


def test_a_refused_picture_writes_nothing(solution, tmp_path):
    with pytest.raises(RenderError):
        render(solution, filename=tmp_path / "b.png", size=(0, 0))
    assert list(tmp_path.iterdir()) == []


def test_the_doors_hold_many_bad_inputs():
    assert len(CAMERAS) + len(PICTURES) + len(ANIMATIONS) >= 50
