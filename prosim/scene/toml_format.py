"""The plain-text scene format: the same CSG tree, materials and camera as a TOML file.

For people who do not write Python (the original PROSIM read a small scene language)::

    # A white room with a lamp               <- first comment: the description
    name = "lamp_room"
    tolerance = 0.01                          # chordal tolerance for curved surfaces

    [parameters]                              # defaults, overridden by load_scene(**params);
    height = 3.0                              # any number below may name one instead

    [materials.white]
    reflectance = [0.7, 0.7, 0.7]
    [materials.light]
    reflectance = 0.8                         # one number = all three bands
    emission = [12, 12, 10]

    [camera]
    eye = [2, 0.4, 1.6]
    target = [2, 3, 1]
    fov = 60

    [enclosure]                               # the room: its inside is the environment
    material = "white"
    box = [4, 5, "height"]
    at = [2, 2.5, 1.5]

    [[objects]]
    name = "table"
    material = "white"                        # inherited by the nodes below
    union = [
      { box = [1.2, 0.8, 0.04], at = [2, 2.5, 0.73] },
      { cylinder = { radius = 0.03, height = 0.71 }, at = [1.5, 2.2, 0.355] },
    ]

A node has one primitive or one boolean, and optionally ``name``, ``material``, ``at``
(a translation) and ``rotate`` (degrees about x, y, z, applied before ``at``).
Primitives: ``box = [x, y, z]``, ``sphere = r``, ``cylinder = {radius, height}``,
``cone = {bottom_radius, top_radius, height}``, ``torus = {major_radius, minor_radius}``,
``wedge = {xsize, ysize, zsize, xmin, zmin, xmax, zmax}``, ``pyramid = {base = [x, y], height}``.
Booleans: ``union = [nodes]``, ``difference = [body, tools...]``, ``intersection = [nodes]``.
Every error names the file and line.
"""
from __future__ import annotations

import re
import tomllib
from pathlib import Path

from ..errors import MaterialError, SceneError, SceneFileError
from ..materials import Material
from ..records import Camera
from .csg import Body, difference, intersection, pyramid, union
from .environment import Environment

PRIMITIVES = ("box", "sphere", "cylinder", "cone", "torus", "wedge", "pyramid")
BOOLEANS = ("union", "difference", "intersection")
NODE_KEYS = {"name", "material", "at", "rotate", *PRIMITIVES, *BOOLEANS}
TOP_KEYS = {"name", "description", "tolerance", "parameters", "materials", "camera",
            "enclosure", "objects"}
PRIMITIVE_FIELDS = {
    "cylinder": ("radius", "height"),
    "cone": ("bottom_radius", "top_radius", "height"),
    "torus": ("major_radius", "minor_radius"),
    "wedge": ("xsize", "ysize", "zsize", "xmin", "zmin", "xmax", "zmax"),
    "pyramid": ("base", "height"),
}


class _Reader:
    """Turns the parsed TOML into an Environment, reporting errors with their line."""

    def __init__(self, path: Path, text: str, params: dict):
        self.path, self.lines = path, text.splitlines()
        self.params = params

    # where things are -----------------------------------------------------------------
    def header_line(self, header: str, occurrence: int = 0) -> int:
        pattern = re.compile(r"^\s*" + re.escape(header) + r"\s*(#.*)?$")
        hits = [i for i, line in enumerate(self.lines) if pattern.match(line)]
        return hits[occurrence] + 1 if occurrence < len(hits) else 1

    def line_of(self, needle: str, start: int) -> int:
        for i in range(start - 1, len(self.lines)):
            if needle in self.lines[i]:
                return i + 1
        return start

    def fail(self, message: str, start: int = 1, needle: str | None = None):
        line = self.line_of(needle, start) if needle else start
        raise SceneFileError(f"{self.path}:{line}: {message}")

    # values ---------------------------------------------------------------------------
    def number(self, value, what: str, start: int):
        if isinstance(value, str):
            if value not in self.params:
                self.fail(f"{what} is {value!r}, which is not a number nor a parameter "
                          f"({', '.join(self.params) or 'none defined'}); define it in "
                          "[parameters]", start, repr(value)[1:-1])
            value = self.params[value]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(f"{what} must be a number, got {value!r}", start, what.split(".")[-1])
        return float(value)

    def vector(self, value, n: int, what: str, start: int):
        if not isinstance(value, list) or len(value) != n:
            self.fail(f"{what} must be a list of {n} numbers, got {value!r}", start,
                      what.split(".")[-1])
        return tuple(self.number(v, what, start) for v in value)

    # sections ---------------------------------------------------------------------------
    def materials(self, table) -> dict[str, Material]:
        start = self.header_line("[materials]")
        if not isinstance(table, dict) or not table:
            self.fail("the file defines no materials; add a [materials.NAME] table", 1)
        out = {}
        for name, spec in table.items():
            line = self.header_line(f"[materials.{name}]")
            if line == 1:
                line = self.line_of(name, start)
            if not isinstance(spec, dict):
                self.fail(f"material {name!r} must be a table of reflectance / emission / "
                          "transmittance", line)
            unknown = set(spec) - {"reflectance", "emission", "transmittance"}
            if unknown:
                key = sorted(unknown)[0]
                self.fail(f"material {name!r}: unknown key {key!r}; valid keys are reflectance, "
                          "emission, transmittance", line, key)
            values = {}
            for key, value in spec.items():
                if isinstance(value, list):
                    values[key] = self.vector(value, 3, f"materials.{name}.{key}", line)
                else:
                    values[key] = (self.number(value, f"materials.{name}.{key}", line),) * 3
            try:
                out[name] = Material(name, **values)
            except MaterialError as exc:
                self.fail(str(exc), line)
        return out

    def node(self, spec, materials, inherited, start: int, where: str) -> Body:
        if not isinstance(spec, dict):
            self.fail(f"{where} must be a table with a primitive or a boolean, got {spec!r}", start)
        unknown = set(spec) - NODE_KEYS
        if unknown:
            key = sorted(unknown)[0]
            self.fail(f"{where}: unknown key {key!r}; a node has one of {', '.join(PRIMITIVES)} "
                      f"or {', '.join(BOOLEANS)}, and optionally name, material, at, rotate",
                      start, key)
        kinds = [k for k in (*PRIMITIVES, *BOOLEANS) if k in spec]
        if len(kinds) != 1:
            self.fail(f"{where} needs exactly one primitive or boolean, found "
                      f"{kinds or 'none'}", start)
        kind = kinds[0]
        material_name = spec.get("material", inherited)
        if material_name is not None and material_name not in materials:
            self.fail(f"{where}: unknown material {material_name!r}; defined: "
                      f"{', '.join(materials)}", start, f'"{material_name}"')
        name = spec.get("name")
        if kind in BOOLEANS:
            children = spec[kind]
            if not isinstance(children, list) or len(children) < (2 if kind != "union" else 1):
                self.fail(f"{where}: {kind} needs a list of nodes", start, kind)
            bodies = [self.node(child, materials, material_name, self.line_of(kind, start),
                                f"{where}.{kind}[{i}]") for i, child in enumerate(children)]
            combine = {"union": union, "difference": difference, "intersection": intersection}[kind]
            body = combine(*bodies, name=name)
        else:
            if material_name is None:
                self.fail(f"{where}: no material; add material = \"NAME\" here or on a node "
                          "around it", start, kind)
            shape = self.primitive(kind, spec[kind], start, where)
            body = Body(shape, materials[material_name], name or kind)
        return self.place(body, spec, start, where)

    def primitive(self, kind: str, value, start: int, where: str):
        import build123d as bd

        what = f"{where}.{kind}"
        if kind == "box":
            return bd.Box(*self.positive(self.vector(value, 3, what, start), what, start))
        if kind == "sphere":
            if isinstance(value, dict):
                value = value.get("radius")
            return bd.Sphere(*self.positive([self.number(value, what, start)], what, start))
        if not isinstance(value, dict):
            self.fail(f"{what} must be a table with {', '.join(PRIMITIVE_FIELDS[kind])}", start, kind)
        fields = PRIMITIVE_FIELDS[kind]
        missing = [f for f in fields if f not in value]
        unknown = sorted(set(value) - set(fields))
        if missing or unknown:
            self.fail(f"{what}: needs {', '.join(fields)}" + (f"; unknown {unknown}" if unknown else "")
                      + (f"; missing {missing}" if missing else ""), start, kind)
        if kind == "pyramid":
            base = self.positive(self.vector(value["base"], 2, f"{what}.base", start), what, start)
            height = self.positive([self.number(value["height"], f"{what}.height", start)], what, start)
            return pyramid(base[0], base[1], height[0])
        args = [self.number(value[f], f"{what}.{f}", start) for f in fields]
        if kind == "cylinder":
            return bd.Cylinder(*self.positive(args, what, start))
        if kind == "cone":
            r1, r2, h = args
            if min(r1, r2) < 0 or h <= 0 or max(r1, r2) <= 0:
                self.fail(f"{what}: radii must be >= 0 (not both 0) and height > 0", start, kind)
            return bd.Cone(r1, r2, h)
        if kind == "torus":
            major, minor = self.positive(args, what, start)
            if minor >= major:
                self.fail(f"{what}: minor_radius {minor} must be smaller than major_radius {major}",
                          start, kind)
            return bd.Torus(major, minor)
        return bd.Wedge(*args)

    def positive(self, values, what, start):
        for v in values:
            if v <= 0:
                self.fail(f"{what}: sizes must be > 0, got {v} (a zero size makes a degenerate "
                          "solid)", start, what.split(".")[-1])
        return values

    def place(self, body: Body, spec, start: int, where: str) -> Body:
        import build123d as bd

        if "rotate" in spec:
            body = body.moved(bd.Rot(*self.vector(spec["rotate"], 3, f"{where}.rotate", start)))
        if "at" in spec:
            body = body.moved(bd.Pos(*self.vector(spec["at"], 3, f"{where}.at", start)))
        return body


def environment_from_toml(path, **params) -> Environment:
    """Read a TOML scene file into an Environment (see the module docstring for the format)."""
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        match = re.search(r"line (\d+)", str(exc))
        line = match.group(1) if match else len(text.splitlines())  # "at end of document"
        raise SceneFileError(f"{path}:{line}: not valid TOML: {exc}") from None
    reader = _Reader(path, text, {})
    unknown = set(data) - TOP_KEYS
    if unknown:
        key = sorted(unknown)[0]
        reader.fail(f"unknown top-level key {key!r}; valid keys: {', '.join(sorted(TOP_KEYS))}",
                    1, key)
    defaults = data.get("parameters", {})
    bad = set(params) - set(defaults)
    if bad:
        reader.fail(f"scene {path.stem!r} has no parameter {sorted(bad)[0]!r}; its parameters "
                    f"are {', '.join(defaults) or 'none'} ([parameters] table)",
                    reader.header_line("[parameters]"))
    reader.params = {**defaults, **params}
    materials = reader.materials(data.get("materials"))
    if "enclosure" not in data:
        reader.fail("the file has no [enclosure] table (the room whose inside is the scene)", 1)
    enclosure = reader.node(data["enclosure"], materials, None, reader.header_line("[enclosure]"),
                            "enclosure")
    objects_spec = data.get("objects", [])
    if not isinstance(objects_spec, list):
        reader.fail("objects must be an array of tables: write each as [[objects]]", 1, "objects")
    objects = [reader.node(spec, materials, None, reader.header_line("[[objects]]", k),
                           f"objects[{k}]")
               for k, spec in enumerate(objects_spec)]
    camera = None
    if "camera" in data:
        c = data["camera"]
        line = reader.header_line("[camera]")
        unknown = set(c) - {"eye", "target", "up", "fov"}
        if unknown:
            reader.fail(f"camera: unknown key {sorted(unknown)[0]!r}; valid: eye, target, up, fov",
                        line, sorted(unknown)[0])
        try:
            camera = Camera(eye=reader.vector(c.get("eye"), 3, "camera.eye", line),
                            target=reader.vector(c.get("target"), 3, "camera.target", line),
                            up=reader.vector(c.get("up", [0, 0, 1]), 3, "camera.up", line),
                            fov=reader.number(c.get("fov", 50), "camera.fov", line))
        except SceneError as exc:
            if isinstance(exc, SceneFileError):
                raise
            reader.fail(str(exc), line)
    description = data.get("description") or _first_comment(text)
    return Environment(enclosure=enclosure, objects=objects, camera=camera,
                       tolerance=reader.number(data.get("tolerance", 0.01), "tolerance", 1),
                       name=str(data.get("name", path.stem)), description=description,
                       parameters=reader.params)


def _first_comment(text: str) -> str:
    for line in text.splitlines():
        if line.startswith("#"):
            return line.lstrip("# ").strip()
    return ""
