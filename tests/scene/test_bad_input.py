"""Every bad input gets a clear error naming the object, the value and the fix."""
import re
import textwrap

import pytest
from build123d import Box, Pos, Shell

from prosim import SceneError, SceneFileError, load_scene
from prosim.scene import Body, Environment
from tests.helpers import LIGHT, RED, WHITE, box_room


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_open_enclosure_says_where_it_is_open():
    box = Box(2, 2, 2)
    open_box = Shell(box.faces()[:-1])  # one face missing
    env = Environment(enclosure=Body(open_box, WHITE, "open room"),
                      objects=[Body(Pos(0, 0, 0) * Box(0.2, 0.2, 0.2), LIGHT, "lamp")])
    with pytest.raises(SceneError, match=r"'open room' is not closed: \d+ open edges, e.g. at \["):
        env.build()


def test_a_face_is_not_a_solid():
    face = Pos(0, 0, 0.5) * Box(1, 1, 1).faces()[0]
    with pytest.raises(SceneError, match="not closed"):
        box_room([Body(face, RED, "sheet")]).build()


def test_non_manifold_solid_is_reported():
    # two boxes sharing one edge, fused into one shape: the edge has four faces
    a = Pos(0.25, 0.25, 0.5) * Box(0.5, 0.5, 0.5)
    b = Pos(-0.25, -0.25, 0.5) * Box(0.5, 0.5, 0.5)
    with pytest.raises(SceneError, match="non-manifold|not a valid closed solid"):
        box_room([Body(a.fuse(b), RED, "bowtie")]).build()


def test_scene_without_emitter():
    with pytest.raises(SceneError, match="has no emitter.*emission"):
        box_room(light=False).build()


def test_degenerate_primitives_are_reported():
    from prosim.scene import pyramid
    with pytest.raises(SceneError, match=r"pyramid\(1, 1, 0\): all sizes must be > 0"):
        pyramid(1, 1, 0)


def test_object_outside_the_enclosure_is_not_lost_silently():
    with pytest.raises(SceneError, match="'far away' leaves no visible surface"):
        box_room([Body(Pos(10, 0, 0) * Box(0.5, 0.5, 0.5), RED, "far away")]).build()


def test_non_body_objects_and_bad_tolerance():
    with pytest.raises(SceneError, match=r"objects\[1\].*not a Body"):
        box_room([Box(1, 1, 1)]).build()
    with pytest.raises(SceneError, match="tolerance"):
        box_room(tolerance=-1).build()
    with pytest.raises(SceneError, match="not a build123d shape"):
        Body("box", RED)


def test_unknown_scene_name_suggests_and_lists():
    with pytest.raises(SceneError, match="unknown scene 'rooom'. Did you mean 'room'.*Known scenes"):
        load_scene("rooom")


def test_script_that_raises_names_the_line(tmp_path):
    path = write(tmp_path, "broken.py", """\
        def scene():
            x = 1
            raise ValueError("the lamp is missing")
        """)
    with pytest.raises(SceneError, match=r"raised ValueError: the lamp is missing \(line 3"):
        load_scene(path)
    # OpenCascade's own exceptions often say nothing: the message says what usually causes them
    flat = write(tmp_path, "flat.py", """\
        from build123d import Box
        def scene():
            return Box(1, 1, 0)
        """)
    with pytest.raises(SceneError, match=r"Standard_DomainError: OpenCascade could not build "
                                         r"the shape.*dimension of zero.*\(line 3"):
        load_scene(flat)


def test_script_returning_the_wrong_type(tmp_path):
    path = write(tmp_path, "wrong.py", "def scene():\n    return 42\n")
    with pytest.raises(SceneError, match="returned int, not prosim.scene.Environment"):
        load_scene(path)


def test_script_without_scene_function_and_unknown_parameter(tmp_path):
    with pytest.raises(SceneError, match="defines no function scene"):
        load_scene(write(tmp_path, "empty.py", "x = 1\n"))
    with pytest.raises(SceneError, match=r"takes the parameters \['size', 'reflectance', 'emission'\]"):
        load_scene("furnace", colour="red")


def test_malformed_toml_gives_the_line(tmp_path):
    path = write(tmp_path, "bad.toml", """\
        name = "bad"
        [materials.white]
        reflectance = [0.7, 0.7
        [enclosure]
        """)
    with pytest.raises(SceneFileError, match=r"bad.toml:4: not valid TOML"):
        load_scene(path)


TOML_OK = """\
    name = "t"
    [materials.white]
    reflectance = [0.7, 0.7, 0.7]
    [materials.light]
    emission = 5
    [enclosure]
    material = "white"
    box = [2, 2, 2]
    [[objects]]
    material = "light"
    box = [0.2, 0.2, 0.2]
    """


@pytest.mark.parametrize("change, line, words", [
    (('material = "light"', 'material = "gold"'), 10, "unknown material 'gold'"),
    (("box = [2, 2, 2]", "box = [2, 2]"), 8, "box must be a list of 3 numbers"),
    (("box = [2, 2, 2]", "box = [2, 0, 2]"), 8, "sizes must be > 0"),
    (("emission = 5", "emission = -5"), 4, "emission red is -5.0"),
    (("box = [0.2, 0.2, 0.2]", "cube = [0.2, 0.2, 0.2]"), 11, "unknown key 'cube'"),
    (("reflectance = [0.7, 0.7, 0.7]", "reflectance = [0.7, 0.7, 0.7]\ncolour = 1"), 4, "unknown key 'colour'"),
])
def test_toml_semantic_errors_give_the_line(tmp_path, change, line, words):
    text = textwrap.dedent(TOML_OK).replace(*change)
    path = tmp_path / "scene.toml"
    path.write_text(text)
    with pytest.raises(SceneFileError) as info:
        load_scene(path)
    assert f"scene.toml:{line}:" in str(info.value)
    assert words in str(info.value)


@pytest.mark.parametrize("tolerance", ["0.01", None, True, float("nan"), -0.01, 0])
def test_a_tolerance_that_is_not_a_positive_length_is_named(tolerance):
    with pytest.raises(SceneError, match=rf"tolerance is {re.escape(repr(tolerance))}; use"):
        box_room(tolerance=tolerance).build()
