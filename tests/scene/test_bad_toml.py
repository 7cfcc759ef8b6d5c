"""Bad TOML scene files (issue 23): each is refused with ``file:line:``, the culprit and a fix.

Every case is a change to one valid file, BASE, that writes each kind of number, table and
node the reader knows. The reader finds these errors before any boolean is evaluated (it
builds the primitives only), so each case takes milliseconds.
"""
import pytest

from prosim import Material, SceneError, SceneFileError
from prosim.scene import Environment, toml_format
from prosim.scene.toml_format import MAX_DEPTH, environment_from_toml

BASE = """\
# a small scene that uses every primitive
name = "t"
tolerance = 0.01
[parameters]
height = 2.0
[materials.white]
reflectance = [0.7, 0.7, 0.7]
[materials.light]
reflectance = 0.5
emission = 5
[camera]
eye = [0, -0.8, 0.5]
target = [0, 0, 0.5]
up = [0, 0, 1]
fov = 60
[enclosure]
material = "white"
box = [2, 2, "height"]
at = [0, 0, 1]
rotate = [0, 0, 10]
[[objects]]
name = "lamp"
material = "light"
box = [0.2, 0.2, 0.05]
at = [0, 0, 1.5]
[[objects]]
name = "things"
material = "white"
union = [
  { sphere = 0.1, at = [0.5, 0, 0.5] },
  { cylinder = { radius = 0.1, height = 0.2 }, at = [-0.5, 0, 0.5] },
  { cone = { bottom_radius = 0.1, top_radius = 0.05, height = 0.3 }, at = [0, 0.5, 0.5] },
  { torus = { major_radius = 0.2, minor_radius = 0.05 }, at = [0, -0.5, 0.5] },
  { pyramid = { base = [0.2, 0.3], height = 0.25 }, at = [-0.5, -0.5, 0.5] },
  { difference = [{ box = [0.2, 0.2, 0.2] }, { box = [0.1, 0.1, 0.3] }], at = [0.5, -0.5, 0] },
]
[[objects]]
name = "wedge"
material = "white"
at = [0.5, 0.5, 0.5]
[objects.wedge]
xsize = 0.2
ysize = 0.3
zsize = 0.4
xmin = 0.05
zmin = 0.06
xmax = 0.15
zmax = 0.16
"""
CAMERA = "[camera]\neye = [0, -0.8, 0.5]\ntarget = [0, 0, 0.5]\nup = [0, 0, 1]\nfov = 60\n"
ENCLOSURE = 'material = "white"\nbox = [2, 2, "height"]\nat = [0, 0, 1]\nrotate = [0, 0, 10]\n'
HEAD = BASE[:BASE.index("[[objects]]")]  # without the objects
UNION = BASE[BASE.index("union = [\n"):BASE.index('[[objects]]\nname = "wedge"')]
MATERIALS = "[materials.white]\nreflectance = [0.7, 0.7, 0.7]\n[materials.light]\n" \
            "reflectance = 0.5\nemission = 5\n"


def nested(depth):
    """BASE and an [[objects]] whose CSG tree is ``depth`` levels deep (itself, unions, a box)."""
    node = "{ box = [0.1, 0.1, 0.1] }"
    for _ in range(depth - 2):
        node = f"{{ union = [{node}] }}"
    return BASE + f'[[objects]]\nmaterial = "white"\nunion = [{node}]\n'


def directory(tmp_path):
    (tmp_path / "scene.toml").mkdir()
    return tmp_path / "scene.toml"


def missing(tmp_path):
    return tmp_path / "scene.toml"


def case(id, change, line, *words, params=None):
    """change: (old, new) or a list of them applied to BASE, a whole text, bytes to write, or a
    function of tmp_path giving the path to read."""
    return pytest.param(change, params or {}, line, words, id=id)


CASES = [
    # top level
    case("tolerance-nan", ("tolerance = 0.01", "tolerance = nan"), 3, "tolerance is nan",
         "finite"),
    case("tolerance-inf", ("tolerance = 0.01", "tolerance = inf"), 3, "tolerance is inf"),
    case("tolerance-zero", ("tolerance = 0.01", "tolerance = 0"), 3, "tolerance is 0",
         "chordal tolerance between 1e-06"),
    case("tolerance-negative", ("tolerance = 0.01", "tolerance = -0.01"), 3,
         "tolerance is -0.01"),
    case("tolerance-huge", ("tolerance = 0.01", "tolerance = 1e9"), 3,
         "tolerance is 1000000000.0"),
    case("tolerance-bool", ("tolerance = 0.01", "tolerance = true"), 3,
         "tolerance must be a number, got True"),
    case("tolerance-date", ("tolerance = 0.01", "tolerance = 1979-05-27"), 3,
         "tolerance must be a number, got datetime.date"),
    case("tolerance-bigint", ("tolerance = 0.01", "tolerance = 1" + "0" * 400), 3,
         "tolerance is <an integer of 1329 bits>, out of range"),
    case("tolerance-5000-digits", ("tolerance = 0.01", "tolerance = 1" + "0" * 5000), 3,
         "not a number PROSIM can read", "4300 digits"),
    case("tolerance-huge-hex", ("tolerance = 0.01", "tolerance = 0x" + "f" * 4000), 3,
         "tolerance is <an integer of 16000 bits>, out of range"),
    case("tolerance-unknown-parameter", ("tolerance = 0.01", 'tolerance = "fine"'), 3,
         "tolerance is 'fine', which is neither a number nor a parameter", "height"),
    case("name-not-string", ('name = "t"', "name = 5"), 2, "name must be a string", "5"),
    case("description-not-string", ('name = "t"', 'name = "t"\ndescription = [1]'), 3,
         "description must be a string", "[1]"),
    case("unknown-top-key", ('name = "t"', 'name = "t"\ncolour = "red"'), 3,
         "unknown top-level key 'colour'"),
    case("unknown-top-table", ("[parameters]", "[lights.a]\nx = 1\n[parameters]"), 4,
         "unknown top-level key 'lights'"),
    case("empty-file", "", 1, "the file is empty"),
    case("comments-only", "# nothing here\n\n", 1, "the file is empty"),
    case("not-toml", ("fov = 60", "fov = 60 60"), 15, "not valid TOML"),
    case("not-toml-unclosed", ("eye = [0, -0.8, 0.5]", "eye = [0, -0.8, 0.5"), 13,
         "not valid TOML"),
    case("duplicate-key", ("fov = 60", "fov = 60\nfov = 70"), 16, "not valid TOML"),
    case("binary-file", b"\x89PNG\r\n\x1a\n\x00\x00\xff\xfe", 1, "not UTF-8 text",
         "byte 0x89"),
    case("latin1-comment", BASE.replace('name = "t"', 'name = "t"  # caf\xe9').encode("latin-1"),
         2, "not UTF-8 text", "byte 0xe9"),
    case("nul-bytes", ("fov = 60", "fov = 60\x00"), 15, "not valid TOML"),
    case("directory", directory, 1, "cannot read the scene file"),
    case("missing-file", missing, 1, "cannot read the scene file"),
    # parameters, in the file
    case("parameter-nan", ("height = 2.0", "height = nan"), 5, "parameters.height is nan"),
    case("parameter-inf", ("height = 2.0", "height = -inf"), 5, "parameters.height is -inf"),
    case("parameter-string", ("height = 2.0", 'height = "tall"'), 5,
         "parameters.height is 'tall'", "stands for a number"),
    case("parameter-bool", ("height = 2.0", "height = true"), 5, "parameters.height is True"),
    case("parameter-huge", ("height = 2.0", "height = 1e9"), 5,
         "parameters.height is 1000000000.0",
         "within 1e+06"),
    case("parameter-huge-octal", ("height = 2.0", "height = 0o" + "7" * 5000), 5,
         "parameters.height is <an integer of 15000 bits>"),
    case("parameter-list", ("height = 2.0", "height = [2]"), 5, "parameters.height is [2]"),
    case("parameters-not-table", [("[parameters]\nheight = 2.0\n", ""),
                                  ("tolerance = 0.01", "tolerance = 0.01\nparameters = 5")],
         4, "parameters must be a table", "5"),
    case("parameter-unknown-name", ("height = 2.0", "width = 2.0"), 18,
         "enclosure.box[2] is 'height', which is neither", "width"),
    # parameters, from outside (load_scene(**params), prosim -p name=value)
    case("given-nan", (), 5, "parameter 'height' given to the scene", "-p height=", "is nan",
         params={"height": float("nan")}),
    case("given-inf", (), 5, "parameter 'height'", "is inf", params={"height": float("inf")}),
    case("given-string", (), 5, "parameter 'height'", "'tall'", "stands for a number",
         params={"height": "tall"}),
    case("given-bool", (), 5, "parameter 'height'", "True", params={"height": True}),
    case("given-huge", (), 5, "parameter 'height'", "1e+300", params={"height": 1e300}),
    case("given-unknown", (), 4, "has no parameter 'colour'", "height",
         params={"colour": 1}),
    case("given-negative-size", (), 18, "enclosure.box[2] is -2", "(parameter 'height')",
         "sizes must be > 0", params={"height": -2}),
    # materials
    case("no-materials", (MATERIALS, ""), 1, "defines no materials"),
    case("reflectance-nan", ("[0.7, 0.7, 0.7]", "[0.7, nan, 0.7]"), 7,
         "materials.white.reflectance[1] is nan"),
    case("emission-inf", ("emission = 5", "emission = inf"), 10,
         "materials.light.emission is inf"),
    case("emission-minus-inf", ("emission = 5", "emission = -inf"), 10,
         "materials.light.emission is -inf"),
    case("emission-huge", ("emission = 5", "emission = 1e300"), 10,
         "materials.light.emission is 1e+300", "from 0 to 1e+12"),
    case("reflectance-huge-negative-int", ("reflectance = 0.5", "reflectance = -1" + "0" * 400),
         9, "materials.light.reflectance is <an integer of 1329 bits>"),
    case("emission-negative", ("emission = 5", "emission = -5"), 8, "emission red is -5.0"),
    case("reflectance-above-one", ("reflectance = 0.5", "reflectance = 1.5"), 8,
         "material 'light'", "must be < 1"),
    case("reflectance-two-bands", ("[0.7, 0.7, 0.7]", "[0.7, 0.7]"), 7,
         "materials.white.reflectance must be a list of 3 numbers"),
    case("reflectance-string", ("reflectance = 0.5", 'reflectance = "shiny"'), 9,
         "materials.light.reflectance is 'shiny', which is neither"),
    case("reflectance-bool", ("reflectance = 0.5", "reflectance = true"), 9,
         "materials.light.reflectance must be a number, got True"),
    case("reflectance-table", ("reflectance = 0.5", "reflectance = { r = 1 }"), 9,
         "materials.light.reflectance must be a number"),
    case("material-unknown-key", ("emission = 5", "emission = 5\ncolour = 1"), 11,
         "materials.light: unknown key 'colour'"),
    case("material-not-table", ("[materials.white]\nreflectance = [0.7, 0.7, 0.7]",
                                "[materials]\nwhite = 5"), 7, "materials.white must be a table",
         "5"),
    case("materials-not-table", [(MATERIALS, ""), ("tolerance = 0.01",
                                                   "tolerance = 0.01\nmaterials = 5")],
         4, "materials must be tables", "5"),
    case("material-empty-name", ("[materials.white]", '[materials.""]'), 6,
         "a material needs a non-empty name"),
    # camera
    case("eye-nan", ("eye = [0, -0.8, 0.5]", "eye = [nan, -0.8, 0.5]"), 12,
         "camera.eye[0] is nan"),
    case("target-inf", ("target = [0, 0, 0.5]", "target = [0, inf, 0.5]"), 13,
         "camera.target[1] is inf"),
    case("up-minus-inf", ("up = [0, 0, 1]", "up = [0, 0, -inf]"), 14, "camera.up[2] is -inf"),
    case("fov-nan", ("fov = 60", "fov = nan"), 15, "camera.fov is nan"),
    case("fov-zero", ("fov = 60", "fov = 0"), 15, "camera.fov is 0", "between 1 and 170"),
    case("fov-180", ("fov = 60", "fov = 180"), 15, "camera.fov is 180"),
    case("fov-bool", ("fov = 60", "fov = true"), 15, "camera.fov must be a number, got True"),
    case("eye-is-target", ("eye = [0, -0.8, 0.5]", "eye = [0, 0, 0.5]"), 13,
         "are the same point"),
    case("up-along-view", ("up = [0, 0, 1]", "up = [0, 2, 0]"), 14,
         "camera.up (0.0, 2.0, 0.0) is zero or along the line of sight"),
    case("up-zero", ("up = [0, 0, 1]", "up = [0, 0, 0]"), 14, "camera.up (0.0, 0.0, 0.0)"),
    case("up-two-numbers", ("up = [0, 0, 1]", "up = [0, 1]"), 14,
         "camera.up must be a list of 3 numbers, got [0, 1]"),
    case("eye-string", ("eye = [0, -0.8, 0.5]", 'eye = "here"'), 12,
         "camera.eye must be a list of 3 numbers, got 'here'"),
    case("eye-far", ("eye = [0, -0.8, 0.5]", "eye = [0, -2e6, 0.5]"), 12,
         "camera.eye[1] is -2000000.0", "within 1e+06"),
    case("camera-unknown-key", ("fov = 60", "fov = 60\nzoom = 2"), 16,
         "camera: unknown key 'zoom'"),
    case("camera-no-target", ("target = [0, 0, 0.5]\n", ""), 11, "camera needs target"),
    case("camera-not-table", [(CAMERA, ""), ("tolerance = 0.01", "tolerance = 0.01\ncamera = 5")],
         4, "camera must be a table", "5"),
    # the enclosure
    case("no-enclosure", ("[enclosure]\n" + ENCLOSURE, ""), 1, "no [enclosure] table"),
    case("enclosure-array", ("[enclosure]", "[[enclosure]]"), 16, "enclosure must be a table"),
    case("box-nan", ('box = [2, 2, "height"]', 'box = [nan, 2, "height"]'), 18,
         "enclosure.box[0] is nan"),
    case("box-two", ('box = [2, 2, "height"]', "box = [2, 2]"), 18,
         "enclosure.box must be a list of 3 numbers, got [2, 2]"),
    case("box-zero", ('box = [2, 2, "height"]', 'box = [2, 0, "height"]'), 18,
         "enclosure.box[1] is 0", "sizes must be > 0"),
    case("box-negative", ('box = [2, 2, "height"]', 'box = [-2, 2, "height"]'), 18,
         "enclosure.box[0] is -2"),
    case("box-tiny", ('box = [2, 2, "height"]', 'box = [1e-9, 2, "height"]'), 18,
         "enclosure.box[0] is 1e-09", "from 1e-06"),
    case("box-huge", ('box = [2, 2, "height"]', 'box = [1e7, 2, "height"]'), 18,
         "enclosure.box[0] is 10000000.0", "to 1e+06"),
    case("box-bool", ('box = [2, 2, "height"]', 'box = [2, true, "height"]'), 18,
         "enclosure.box[1] must be a number, got True"),
    case("box-string", ('box = [2, 2, "height"]', 'box = "big"'), 18,
         "enclosure.box must be a list of 3 numbers, got 'big'"),
    case("at-nan", ("at = [0, 0, 1]", "at = [0, 0, nan]"), 19, "enclosure.at[2] is nan"),
    case("at-far", ("at = [0, 0, 1]", "at = [0, 0, 1e7]"), 19, "enclosure.at[2] is 10000000.0",
         "within 1e+06"),
    case("at-two", ("at = [0, 0, 1]", "at = [0, 0]"), 19, "enclosure.at must be a list of 3"),
    case("rotate-inf", ("rotate = [0, 0, 10]", "rotate = [inf, 0, 10]"), 20,
         "enclosure.rotate[0] is inf"),
    case("rotate-400", ("rotate = [0, 0, 10]", "rotate = [0, 0, 400]"), 20,
         "enclosure.rotate[2] is 400", "between -360 and 360 degrees"),
    case("rotate-string", ("rotate = [0, 0, 10]", 'rotate = [0, 0, "spin"]'), 20,
         "enclosure.rotate[2] is 'spin'"),
    case("enclosure-unknown-material", ('material = "white"\nbox = [2, 2,',
                                        'material = "gold"\nbox = [2, 2,'), 17,
         "enclosure: unknown material 'gold'", "white, light"),
    case("enclosure-material-number", ('material = "white"\nbox = [2, 2,',
                                       'material = 5\nbox = [2, 2,'), 17,
         "enclosure.material must be a string", "5"),
    case("enclosure-material-list", ('material = "white"\nbox = [2, 2,',
                                     'material = ["white"]\nbox = [2, 2,'), 17,
         "enclosure.material must be a string", "['white']"),
    case("enclosure-no-material", ('material = "white"\nbox = [2, 2,', "box = [2, 2,"), 17,
         "enclosure: no material"),
    case("enclosure-unknown-key", ("rotate = [0, 0, 10]", "rotate = [0, 0, 10]\ncolour = 1"), 21,
         "enclosure: unknown key 'colour'"),
    case("enclosure-two-primitives", ("rotate = [0, 0, 10]", "rotate = [0, 0, 10]\nsphere = 1"),
         16, "enclosure needs exactly one primitive or boolean", "'box', 'sphere'"),
    case("enclosure-no-primitive", ('box = [2, 2, "height"]\n', ""), 16,
         "enclosure needs exactly one primitive or boolean, found none"),
    # objects and their nodes
    case("objects-and-array-of-objects", ('name = "t"', 'name = "t"\nobjects = 5'), 22,
         "not valid TOML"),  # [[objects]] after objects = 5: TOML itself refuses it
    case("objects-number", HEAD.replace('name = "t"', 'name = "t"\nobjects = 5'), 3,
         "objects must be an array of tables", "5"),
    case("object-not-table", HEAD.replace('name = "t"', 'name = "t"\nobjects = [1, 2]'), 3,
         "objects[0] must be a table", "got 1"),
    case("objects-inline-second-nan", HEAD.replace('name = "t"', 'name = "t"\nobjects = [\n'
                                                   '  { material = "light", box = [1, 1, 1] },\n'
                                                   '  { material = "light", box = [1, nan, 1] },'
                                                   '\n]'), 5, "objects[1].box[1] is nan"),
    case("sphere-nan", ("box = [0.2, 0.2, 0.05]", "sphere = nan"), 24, "objects[0].sphere is nan"),
    case("sphere-table-inf", ("box = [0.2, 0.2, 0.05]", "sphere = { radius = inf }"), 24,
         "objects[0].sphere.radius is inf"),
    case("sphere-table-unknown", ("box = [0.2, 0.2, 0.05]", "sphere = { r = 1 }"), 24,
         "objects[0].sphere: needs radius", "unknown ['r']"),
    case("object-name-number", ('name = "lamp"', "name = 5"), 22,
         "objects[0].name must be a string"),
    case("object-unknown-material", ('material = "light"', 'material = "gold"'), 23,
         "objects[0]: unknown material 'gold'"),
    case("object-at-nan", ("at = [0, 0, 1.5]", "at = [0, nan, 1.5]"), 25,
         "objects[0].at[1] is nan"),
    case("union-sphere-inf", ("sphere = 0.1", "sphere = inf"), 30,
         "objects[1].union[0].sphere is inf"),
    case("union-sphere-negative", ("sphere = 0.1", "sphere = -0.1"), 30,
         "objects[1].union[0].sphere is -0.1", "sizes must be > 0"),
    case("cylinder-radius-nan", ("radius = 0.1, height = 0.2", "radius = nan, height = 0.2"), 31,
         "objects[1].union[1].cylinder.radius is nan"),
    case("cylinder-height-zero", ("radius = 0.1, height = 0.2", "radius = 0.1, height = 0"), 31,
         "objects[1].union[1].cylinder.height is 0"),
    case("cylinder-missing-height", ("radius = 0.1, height = 0.2", "radius = 0.1"), 31,
         "objects[1].union[1].cylinder: needs radius, height", "missing ['height']"),
    case("cylinder-unknown-field", ("radius = 0.1, height = 0.2",
                                    "radius = 0.1, height = 0.2, depth = 1"), 31,
         "unknown ['depth']"),
    case("cylinder-number", ("{ radius = 0.1, height = 0.2 }", "0.1"), 31,
         "objects[1].union[1].cylinder must be a table {radius, height}, got 0.1"),
    case("cone-radius-nan", ("bottom_radius = 0.1", "bottom_radius = nan"), 32,
         "objects[1].union[2].cone.bottom_radius is nan"),
    case("cone-radius-negative", ("bottom_radius = 0.1", "bottom_radius = -0.1"), 32,
         "cone.bottom_radius is -0.1"),
    case("cone-both-zero", ("bottom_radius = 0.1, top_radius = 0.05",
                            "bottom_radius = 0, top_radius = 0"), 32, "must differ"),
    case("cone-equal-radii", ("top_radius = 0.05", "top_radius = 0.1"), 32, "must differ",
         "write a cylinder"),
    case("torus-major-nan", ("major_radius = 0.2", "major_radius = nan"), 33,
         "objects[1].union[3].torus.major_radius is nan"),
    case("torus-minor-inf", ("minor_radius = 0.05", "minor_radius = inf"), 33,
         "objects[1].union[3].torus.minor_radius is inf"),
    case("torus-minor-too-big", ("minor_radius = 0.05", "minor_radius = 0.2"), 33,
         "minor_radius 0.2 must be smaller than major_radius 0.2"),
    case("pyramid-base-one", ("base = [0.2, 0.3]", "base = [0.2]"), 34,
         "objects[1].union[4].pyramid.base must be a list of 2 numbers"),
    case("pyramid-base-nan", ("base = [0.2, 0.3]", "base = [0.2, nan]"), 34,
         "objects[1].union[4].pyramid.base[1] is nan"),
    case("pyramid-height-minus-inf", ("height = 0.25", "height = -inf"), 34,
         "objects[1].union[4].pyramid.height is -inf"),
    case("difference-inner-nan", ("{ box = [0.1, 0.1, 0.3] }", "{ box = [0.1, nan, 0.3] }"), 35,
         "objects[1].union[5].difference[1].box[1] is nan"),
    case("difference-one-child", ("[{ box = [0.2, 0.2, 0.2] }, { box = [0.1, 0.1, 0.3] }]",
                                  "[{ box = [0.2, 0.2, 0.2] }]"), 35,
         "objects[1].union[5].difference needs a list of at least 2 nodes"),
    case("union-empty", (UNION, "union = []\n"), 29,
         "objects[1].union needs a list of at least 1 nodes, got []"),
    case("union-number", (UNION, "union = 5\n"), 29,
         "objects[1].union needs a list of at least 1 nodes, got 5"),
    case("union-child-number", ("{ sphere = 0.1, at = [0.5, 0, 0.5] }", "7"), 30,
         "objects[1].union[0] must be a table", "got 7"),
    case("union-child-unknown-key", ("{ sphere = 0.1,", "{ sphere = 0.1, shiny = true,"), 30,
         "objects[1].union[0]: unknown key 'shiny'"),
    # the same key in every child: the line is the failing child's, not the first one's
    case("union-third-at-nan", ("at = [0, 0.5, 0.5]", "at = [0, nan, 0.5]"), 32,
         "objects[1].union[2].at[1] is nan"),
    case("union-sixth-at-inf", ("at = [0.5, -0.5, 0]", "at = [0.5, -0.5, inf]"), 35,
         "objects[1].union[5].at[2] is inf"),
    case("wedge-xsize-nan", ("xsize = 0.2", "xsize = nan"), 42, "objects[2].wedge.xsize is nan"),
    case("wedge-zmin-inf", ("zmin = 0.06", "zmin = inf"), 46, "objects[2].wedge.zmin is inf"),
    case("wedge-xmax-below-xmin", ("xmax = 0.15", "xmax = 0.01"), 41, "xmax must be >= xmin",
         "-0.04"),
    case("wedge-zmax-below-zmin", ("zmax = 0.16", "zmax = 0.0"), 41, "zmax must be >= zmin"),
    case("wedge-missing-zmax", ("zmax = 0.16\n", ""), 41, "objects[2].wedge", "missing ['zmax']"),
    case("wedge-at-far", ("at = [0.5, 0.5, 0.5]", "at = [0.5, 0.5, -1e300]"), 40,
         "objects[2].at[2] is -1e+300"),
    case("second-boolean-on-a-shared-line", BASE + '[[objects]]\nmaterial = "white"\n'
         'union = [{ difference = [{ box = [0.3, 0.3, 0.3] }, { sphere = 0.1 }] }, '
         '{ difference = [\n  { box = [0.3, 0.3, 0.3] },\n  { sphere = nan },\n] }]\n', 53,
         "objects[3].union[1].difference[1].sphere is nan"),
    case("too-deep", nested(MAX_DEPTH + 1), 51, f"nested more than MAX_DEPTH = {MAX_DEPTH}"),
    case("too-deep-for-toml", BASE + "x = " + "[" * 3000 + "]" * 3000 + "\n", 49,
         "nested too deeply"),
]


def write(tmp_path, change):
    """The path of a scene file made by ``change`` (see :func:`case`)."""
    if callable(change):
        return change(tmp_path)
    path = tmp_path / "scene.toml"
    if isinstance(change, bytes):
        path.write_bytes(change)
        return path
    text = change if isinstance(change, str) else BASE
    if not isinstance(change, str):
        for old, new in [change] if isinstance(change, tuple) and change else change:
            assert text.count(old) == 1, f"{old!r} is not in BASE exactly once"
            text = text.replace(old, new)
    path.write_text(text, encoding="utf-8")
    return path


def test_base_is_valid(tmp_path):
    environment = environment_from_toml(write(tmp_path, ()))
    assert isinstance(environment, Environment)
    assert [o.name for o in environment.objects] == ["lamp", "things", "wedge"]
    assert environment.camera.fov == 60 and environment.tolerance == 0.01
    assert environment.description == "a small scene that uses every primitive"
    # the limits of the nesting and of the parameters are not off by one
    assert environment_from_toml(write(tmp_path, nested(MAX_DEPTH))).objects[-1]
    assert environment_from_toml(write(tmp_path, ()), height=3).parameters == {"height": 3}


def test_the_table_is_large():
    assert len({p.id for p in CASES}) == len(CASES) >= 70


@pytest.mark.parametrize("change, params, line, words", CASES)
def test_bad_toml_is_refused_with_file_line_and_culprit(tmp_path, change, params, line, words):
    path = write(tmp_path, change)
    with pytest.raises(SceneError) as info:
        environment_from_toml(path, **params)
    assert isinstance(info.value, SceneFileError)
    message = str(info.value)
    assert message.startswith(f"{path}:{line}: "), message
    for word in words:
        assert word in message, message


def many_materials(n):
    lines = ['name = "many"']
    for k in range(n):
        lines += [f"[materials.m{k}]", f"reflectance = [0.5, 0.5, {k / n / 2}]"]
    lines += ["emission = 5", "[enclosure]", 'material = "m0"', "box = [2, 2, 2]",
              "[[objects]]", f'material = "m{n - 1}"', "box = [0.2, 0.2, 0.2]"]
    return "\n".join(lines) + "\n"


def test_twenty_thousand_materials(tmp_path, monkeypatch):
    # used to take minutes: each material's line was found by a scan of the whole file
    n = 20_000
    path = tmp_path / "many.toml"
    path.write_text(many_materials(n))
    made = []

    def material(*args, **kwargs):
        made.append(Material(*args, **kwargs))
        return made[-1]

    monkeypatch.setattr(toml_format, "Material", material)
    environment = environment_from_toml(path)
    assert len(made) == n and len({m.name for m in made}) == n
    assert made[1].reflectance == (0.5, 0.5, 1 / n / 2)
    lamp = environment.objects[0]
    assert lamp.material.name == f"m{n - 1}" and lamp.material.emission == (5, 5, 5)
