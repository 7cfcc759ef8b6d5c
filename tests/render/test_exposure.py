"""The exposure rule and the scenes' cameras (issue 25): every scene's camera shows its light
and its objects, and its picture shows at most SHARE of its lit pixels at white."""
import numpy as np
import pytest

import prosim
from prosim.photometry import auto_exposure
from prosim.render.exposure import (SHARE, buffer_size, seen_patches, view_exposure,
                                    white_share)
from prosim.scene.loader import SCENES_DIR
from prosim.testing import unit_cube

SCENES = sorted(p.stem for p in SCENES_DIR.iterdir() if p.suffix in (".py", ".toml"))
# solids no camera outside them can see, and why
HIDDEN = {"hollow_pyramid": {"lamp"},          # inside the glass pyramid: the glass glows
          "room": {"bulb"}, "room_evening": {"bulb"}}     # inside the lampshade


@pytest.fixture(scope="module", params=SCENES)
def solved(request):
    scene = prosim.load_scene(request.param)
    patches = prosim.make_patches(scene)
    factors = prosim.form_factors(patches, "hemicube", resolution=16)
    return request.param, scene, prosim.solve(patches, factors, "auto")


def test_every_scene_is_in_the_list():
    assert {"cornell_box", "room", "hollow_pyramid", "two_boxes"} <= set(SCENES)


def test_every_scenes_camera_shows_its_light_and_its_objects(solved):
    name, scene, solution = solved
    patches = solution.patches
    seen = seen_patches(patches, patches.camera, (320, 240))
    shown = np.unique(seen[seen >= 0])
    solids = {scene.solid_names[s] for s in scene.face_solid[patches.source_face[shown]]}
    missing = set(scene.solid_names) - solids - HIDDEN.get(name, set())
    assert not missing, f"{name}'s camera does not show {sorted(missing)}"
    emitting = patches.emission.max(axis=1) > 0
    if name != "hollow_pyramid":
        assert emitting[shown].any(), f"{name}'s camera shows none of its lights"
    assert (seen >= 0).mean() > 0.6, f"{name}'s camera looks at nothing in most of its picture"


def test_no_scenes_picture_shows_more_than_its_share_of_lit_pixels_at_white(solved):
    name, _, solution = solved
    patches = solution.patches
    picture = prosim.render(solution, size=(320, 240))
    assert white_share(patches, patches.camera, picture) <= SHARE, name


def test_the_rule_only_ever_lowers_the_area_rule_and_only_for_what_the_camera_sees():
    patches = unit_cube(4)
    radiosity = np.ones((patches.n, 3))
    floor = np.flatnonzero(patches.normals[:, 2] > 0.5)
    radiosity[floor] = 20.0                      # the floor: a sixth of the area, very bright
    area_rule = auto_exposure(patches, radiosity)
    down = prosim.Camera(eye=(0.5, 0.5, 0.9), target=(0.5, 0.5, 0.0), up=(0, 1, 0), fov=60)
    up = prosim.Camera(eye=(0.5, 0.5, 0.1), target=(0.5, 0.5, 1.0), up=(0, 1, 0), fov=60)
    assert view_exposure(patches, radiosity, [up]) == area_rule      # sees no floor
    assert view_exposure(patches, radiosity, [down]) == pytest.approx(0.9 / 20.0)
    assert view_exposure(patches, radiosity, [up, down]) == pytest.approx(0.9 / 20.0)


def test_the_item_buffer_sees_what_the_picture_shows():
    patches = unit_cube(2)
    camera = prosim.Camera(eye=(0.5, 0.5, 0.5), target=(0.5, 0.5, 1.0), up=(0, 1, 0), fov=60)
    seen = seen_patches(patches, camera, (40, 30))
    ceiling = set(np.flatnonzero(patches.normals[:, 2] < -0.5))
    assert set(np.unique(seen)) == ceiling        # a 60 degree view up sees only the ceiling
    # its four quads in the four quarters of the picture
    quarters = {seen[:15, :20].flat[0], seen[:15, 20:].flat[0], seen[15:, :20].flat[0],
                seen[15:, 20:].flat[0]}
    assert quarters == ceiling
    outside = prosim.Camera(eye=(0.5, -2.0, 0.5), target=(0.5, 0.5, 0.5), fov=20)
    behind = seen_patches(patches, outside, (40, 30))         # through the near wall's back
    near_wall = set(np.flatnonzero(patches.normals[:, 1] > 0.5))
    far_wall = set(np.flatnonzero(patches.normals[:, 1] < -0.5))
    shown = set(np.unique(behind[behind >= 0]))
    assert not shown & near_wall and far_wall <= shown


def test_the_pixels_are_counted_at_the_pictures_own_aspect():
    assert buffer_size((800, 600)) == (160, 120)
    assert buffer_size((1600, 900)) == (185, 104)
    assert buffer_size((64, 48)) == (64, 48)             # a small picture: its own pixels
    patches = unit_cube(2)
    radiosity = np.ones((patches.n, 3))
    radiosity[np.abs(patches.normals[:, 2]) < 0.5] = 20.0         # bright walls
    camera = prosim.Camera(eye=(0.5, 0.5, 0.5), target=(0.5, 0.5, 1.0), up=(0, 1, 0), fov=60)
    four_by_three = view_exposure(patches, radiosity, [camera], (800, 600))  # the ceiling only
    wide = view_exposure(patches, radiosity, [camera], (900, 300))           # walls at its sides
    assert four_by_three == auto_exposure(patches, radiosity)
    assert wide == pytest.approx(0.9 / 20.0)


def test_a_3d_view_takes_the_pictures_exposure():
    from prosim.render.tonemap import tone_map
    from prosim.render.views import painting

    scene = prosim.load_scene("hollow_pyramid")
    patches = prosim.make_patches(scene)
    solution = prosim.solve(patches, prosim.form_factors(patches, "hemicube", resolution=16),
                            "auto")
    rule = view_exposure(patches, solution.radiosity)
    assert rule < auto_exposure(patches, solution.radiosity)    # the glass lowers it
    _, paint = painting(solution, "radiosity", None)
    assert np.array_equal(paint(solution.radiosity),
                          tone_map(solution.radiosity, rule))
