"""Fuzzing the TOML scene reader: whatever the file says, it gives an Environment or a
ProsimError, never another exception (issue 23: nothing silently wrong under bad input).

Two sources of files: any text (and bytes) at all, and scene documents built from the reader's
own vocabulary. Those start as whole valid scenes (every primitive, nested booleans, a camera,
parameters) and then get a few mutations anywhere in the tree: a value made nan, inf, huge,
negative, zero, a boolean, a string, a list of the wrong length; a key dropped, or one added
that does not belong there. So the fuzz reaches every part of the reader, not only its first
table.
"""
import copy
import json
import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from prosim.errors import ProsimError, SceneFileError
from prosim.scene import Environment
from prosim.scene.toml_format import (BOOLEANS, CAMERA_KEYS, MATERIAL_KEYS, NODE_KEYS,
                                      PRIMITIVE_FIELDS, PRIMITIVES, TOP_KEYS,
                                      environment_from_toml)

FUZZ = settings(deadline=2000, derandomize=True, database=None)  # 2 s an example, at most


@pytest.fixture(autouse=True, scope="module")
def build123d_imported():
    """Import build123d (seconds) before the examples run, not within one's deadline."""
    import build123d  # noqa: F401


def read(directory, text, **params):
    """environment_from_toml on ``text`` (str or bytes): the Environment, or None where it
    raised a ProsimError. Any other exception fails the test."""
    path = directory / "fuzz.toml"
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    try:
        environment = environment_from_toml(path, **params)
    except ProsimError as exc:
        if isinstance(exc, SceneFileError):
            assert str(exc).startswith(f"{path}:"), str(exc)
        return None
    assert isinstance(environment, Environment)
    return environment


# valid scenes from the reader's vocabulary ------------------------------------------------
SIZE = st.floats(0.05, 0.5)
COORD = st.floats(-1, 1)
MATERIAL_NAMES = ("white", "red", "light")


def vec(number, n=3):
    return st.lists(number, min_size=n, max_size=n)


FIELDS = {  # valid values of the primitives written as tables
    "sphere": {"radius": SIZE},
    "cylinder": {"radius": SIZE, "height": SIZE},
    "cone": {"bottom_radius": st.floats(0.3, 0.5), "top_radius": st.just(0) | st.floats(0.01, 0.2),
             "height": SIZE},
    "torus": {"major_radius": st.floats(0.3, 0.5), "minor_radius": st.floats(0.05, 0.2)},
    "wedge": {"xsize": SIZE, "ysize": SIZE, "zsize": SIZE, "xmin": st.floats(0, 0.1),
              "zmin": st.floats(0, 0.1), "xmax": st.floats(0.1, 0.2), "zmax": st.floats(0.1, 0.2)},
    "pyramid": {"base": vec(SIZE, 2), "height": SIZE},
}
PRIMITIVE = st.one_of(st.fixed_dictionaries({"box": vec(SIZE)}),
                      st.fixed_dictionaries({"sphere": SIZE}),
                      *[st.fixed_dictionaries({kind: st.fixed_dictionaries(table)})
                        for kind, table in FIELDS.items()])
PLACE = {"name": st.sampled_from(["a", "b c", "é"]), "at": vec(COORD),
         "rotate": vec(st.floats(-90, 90)), "material": st.sampled_from(MATERIAL_NAMES)}


def with_place(core):
    return st.builds(lambda core, extra: {**extra, **core}, core,
                     st.fixed_dictionaries({}, optional=PLACE))


def boolean(children):
    return with_place(st.builds(
        lambda kind, nodes: {kind: nodes}, st.sampled_from(BOOLEANS),
        st.lists(children, min_size=2, max_size=3)))


NODE = st.recursive(with_place(PRIMITIVE), boolean, max_leaves=5).map(
    lambda node: {"material": "red", **node})  # every leaf has one, inherited or its own
MATERIALS = st.fixed_dictionaries({
    "white": st.fixed_dictionaries({"reflectance": vec(st.floats(0, 0.45))}),
    "red": st.fixed_dictionaries({"reflectance": st.floats(0, 0.9)},
                                 optional={"transmittance": st.floats(0, 0.05)}),
    "light": st.fixed_dictionaries({"emission": st.floats(1, 20) | vec(st.floats(1, 20))}),
})
CAMERA = st.fixed_dictionaries(
    {"eye": st.just([0, -1.5, 1]), "target": st.tuples(COORD, st.floats(0, 1), COORD).map(list)},
    optional={"up": st.just([0, 0, 1]), "fov": st.floats(1, 170)})
ENCLOSURE = st.fixed_dictionaries({"material": st.just("white"),
                                   "box": st.sampled_from([[4, 4, "height"], [4, 4, 3]])},
                                  optional={"at": vec(COORD), "rotate": vec(st.floats(-5, 5))})
SCENE = st.fixed_dictionaries(
    {"parameters": st.fixed_dictionaries({"height": st.floats(2, 3)}), "materials": MATERIALS,
     "enclosure": ENCLOSURE},
    optional={"name": st.just("fuzz"), "description": st.just("a fuzzed scene"),
              "tolerance": st.floats(0.01, 0.1), "camera": CAMERA,
              "objects": st.lists(NODE, max_size=3)})

# mutations ---------------------------------------------------------------------------------
NUMBER = st.sampled_from([math.nan, math.inf, -math.inf, 0, -0.0, -1, 1e-12, 1e-7, 2e6,
                          10 ** 30, -(10 ** 400), 16 ** 4000, 1e308, True, "height", "nope"])
JUNK = NUMBER | st.sampled_from(["", "white", [], [1], [1, 2, 3, 4], [[1, 2, 3]], {},
                                 {"x": 1}, {"box": [1, 1, 1]}, "1979-05-27"])
KEYS = st.sampled_from(sorted({*TOP_KEYS, *NODE_KEYS, *CAMERA_KEYS, *MATERIAL_KEYS,
                               *(f for fields in PRIMITIVE_FIELDS.values() for f in fields),
                               "colour", "x", ""}))


def places(data, out):
    """Every (container, key or index) in ``data``, depth first."""
    items = data.items() if isinstance(data, dict) else enumerate(data)
    for key, value in list(items):
        out.append((data, key))
        if isinstance(value, (dict, list)):
            places(value, out)
    return out


@st.composite
def mutated(draw, scene=SCENE, most=3):
    data = copy.deepcopy(draw(scene))  # strategies share their lists: mutate copies
    for _ in range(draw(st.integers(0, most))):
        spots = places(data, [])
        container, key = draw(st.sampled_from(spots))
        action = draw(st.sampled_from(["junk", "junk", "drop", "add", "nest"]))
        if action == "junk":
            container[key] = copy.deepcopy(draw(JUNK))
        elif action == "drop" and isinstance(container, dict):
            del container[key]
        elif action == "drop":
            container.pop(key)
        elif action == "add" and isinstance(container[key], dict):
            container[key][draw(KEYS)] = copy.deepcopy(draw(JUNK))
        else:  # a value where a list or table is wanted, or the other way round
            container[key] = [container[key]] if draw(st.booleans()) else {"x": container[key]}
    return data


# writing TOML ----------------------------------------------------------------------------
def value(v) -> str:
    """``v`` written inline as TOML (which has nan and inf, and unquoted dates)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float) and not math.isfinite(v):
        return "nan" if math.isnan(v) else "inf" if v > 0 else "-inf"
    if isinstance(v, int) and v > 10 ** 1000:
        return hex(v)  # Python prints no integer of more than 4300 digits; TOML reads hex
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return v if v == "1979-05-27" else json.dumps(v, ensure_ascii=False)
    if isinstance(v, list):
        return "[" + ", ".join(value(x) for x in v) + "]"
    return "{" + ", ".join(f"{json.dumps(k)} = {value(x)}" for k, x in v.items()) + "}"


def pairs(table: dict) -> list[str]:
    return [f"{json.dumps(k)} = {value(v)}" for k, v in table.items()]


def document(data: dict, tables: bool) -> str:
    """TOML text for ``data``: when ``tables``, tables as [headers], materials as
    [materials.NAME] and objects as [[objects]]; otherwise everything inline."""
    def is_table(key):
        v = data[key]
        return tables and (isinstance(v, dict) or key == "objects" and isinstance(v, list)
                           and v and all(isinstance(x, dict) for x in v))

    lines = pairs({k: v for k, v in data.items() if not is_table(k)})
    for key in filter(is_table, data):
        if isinstance(data[key], list):  # the objects
            for item in data[key]:
                lines += ["[[objects]]", *pairs(item)]
        elif key == "materials":
            tabled = {k: v for k, v in data[key].items() if isinstance(v, dict)}
            lines += ["[materials]", *pairs({k: v for k, v in data[key].items()
                                             if k not in tabled})]
            for name, spec in tabled.items():
                lines += [f"[materials.{json.dumps(name)}]", *pairs(spec)]
        else:
            lines += [f"[{key}]", *pairs(data[key])]
    return "\n".join(lines) + "\n"


# the properties -----------------------------------------------------------------------------
def test_the_vocabulary_is_the_readers():
    """The documents use all the reader's names: a primitive added to it must be added here."""
    assert set(FIELDS) | {"box"} == set(PRIMITIVES) and set(FIELDS) == set(PRIMITIVE_FIELDS)
    assert {*PLACE, *PRIMITIVES, *BOOLEANS} == NODE_KEYS
    assert all(set(FIELDS[kind]) == set(fields) for kind, fields in PRIMITIVE_FIELDS.items())


@settings(FUZZ, max_examples=25)
@given(data=SCENE, tables=st.booleans())
def test_the_unmutated_documents_are_valid_scenes(tmp_path_factory, data, tables):
    """So the mutations below start from scenes the reader accepts, and reach deep into it."""
    environment = read(tmp_path_factory.getbasetemp(), document(data, tables))
    assert environment is not None
    assert len(environment.objects) == len(data.get("objects", []))


@settings(FUZZ, max_examples=500)
@given(text=st.text())
def test_any_text_gives_an_environment_or_a_prosim_error(tmp_path_factory, text):
    read(tmp_path_factory.getbasetemp(), text)


@settings(FUZZ, max_examples=300)
@given(data=st.binary(max_size=300))
def test_any_bytes_give_an_environment_or_a_prosim_error(tmp_path_factory, data):
    read(tmp_path_factory.getbasetemp(), data)


PARAMS = st.integers(0, 4).flatmap(lambda k: st.just({}) if k else st.fixed_dictionaries(
    {}, optional={"height": JUNK | st.floats(2, 3), "width": st.just(1.0)}))


@settings(FUZZ, max_examples=300)
@given(data=mutated(), tables=st.booleans(), params=PARAMS)
def test_mutated_scenes_give_an_environment_or_a_prosim_error(tmp_path_factory, data, tables,
                                                              params):
    read(tmp_path_factory.getbasetemp(), document(data, tables), **params)
