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

A scene may instead be a mesh or STEP file (:func:`prosim.scene.from_mesh`): ``mesh =
"model.obj"`` (relative to the TOML file) in place of [enclosure] and [[objects]], with a
[materials.NAME] table for each of the model's groups (an OBJ's ``usemtl`` names, a glTF's
geometry names, the file's stem for STL and PLY) and an optional [camera].

A node has one primitive or one boolean, and optionally ``name``, ``material``, ``at``
(a translation) and ``rotate`` (degrees about x, y, z, applied before ``at``).
Primitives: ``box = [x, y, z]``, ``sphere = r``, ``cylinder = {radius, height}``,
``cone = {bottom_radius, top_radius, height}``, ``torus = {major_radius, minor_radius}``,
``wedge = {xsize, ysize, zsize, xmin, zmin, xmax, zmax}``, ``pyramid = {base = [x, y], height}``.
Booleans: ``union = [nodes]``, ``difference = [body, tools...]``, ``intersection = [nodes]``.

Limits
------
Every error is a :class:`~prosim.errors.SceneFileError` whose message starts with
``file:line:`` and names the dotted key (``objects[0].torus.major_radius``) and its value.
Nothing the reader cannot mean reaches build123d or OpenCASCADE:

* every number is finite (TOML allows ``nan`` and ``inf``) and no boolean stands for one;
* coordinates (``at``, wedge ``xmin`` ... ``zmax``, camera ``eye``, ``target``, ``up``) lie
  within ``MAX_MAGNITUDE`` = 1e6 scene units of the origin;
* sizes, radii and ``tolerance`` lie in [``MIN_SIZE``, ``MAX_MAGNITUDE``] = [1e-6, 1e6]
  (OpenCASCADE takes lengths below 1e-7 for zero); a cone radius may also be 0; a cone's
  radii differ, a torus's minor radius is below its major one, a wedge's top face has
  ``xmin <= xmax`` and ``zmin <= zmax``, each by ``MIN_SIZE`` at least or not at all;
* ``rotate`` angles lie in [-``MAX_ANGLE``, ``MAX_ANGLE``] = [-360, 360] degrees;
* material values are at most ``MAX_EMISSION`` = 1e12 (their own ranges are Material's);
* the camera's ``fov`` lies in [1, 170] degrees, ``eye`` is not ``target``, and ``up`` is not
  along the line of sight;
* CSG nodes nest at most ``MAX_DEPTH`` = 64 levels deep;
* parameters, in [parameters] or given from outside (``load_scene(**params)``,
  ``prosim ... -p name=value``), are finite numbers within ``MAX_MAGNITUDE``;
* the file is UTF-8 text (a byte-order mark is allowed).

Reading takes time linear in the file: table headers and ``key =`` lines are indexed once.
"""
from __future__ import annotations

import math
import re
import reprlib
import tomllib
from pathlib import Path

from ..errors import MaterialError, SceneError, SceneFileError
from ..materials import Material
from ..records import Camera
from .csg import Body, difference, intersection, pyramid, union
from .meshes import from_mesh
from .environment import Environment
from .toml_lines import Span, TomlLines

MAX_MAGNITUDE = 1e6   # scene units: no coordinate, size or parameter is larger
MIN_SIZE = 1e-6       # scene units: OpenCASCADE's Precision::Confusion (1e-7) is zero to it
MAX_ANGLE = 360.0     # degrees: a full turn either way reaches every orientation
MAX_EMISSION = 1e12   # leaves float64 headroom for radiosities times areas up to 1e12
MAX_DEPTH = 64        # CSG levels; no scene needs more, and a union takes any number of nodes

# what a number stands for: (lowest, highest, what to give instead)
COORDINATE = (-MAX_MAGNITUDE, MAX_MAGNITUDE,
              f"a coordinate within {MAX_MAGNITUDE:g} scene units of the origin")
SIZE = (MIN_SIZE, MAX_MAGNITUDE, f"a size: sizes must be > 0, from {MIN_SIZE:g} (OpenCASCADE "
        f"takes shorter lengths for zero) to {MAX_MAGNITUDE:g} scene units")
TOLERANCE = (MIN_SIZE, MAX_MAGNITUDE, f"a chordal tolerance between {MIN_SIZE:g} and "
             f"{MAX_MAGNITUDE:g} scene units, such as 0.01")
RADIUS = (0.0, MAX_MAGNITUDE, f"a radius between 0 and {MAX_MAGNITUDE:g} scene units")
ANGLE = (-MAX_ANGLE, MAX_ANGLE, f"an angle between {-MAX_ANGLE:g} and {MAX_ANGLE:g} degrees")
FOV = (1.0, 170.0, "a vertical field of view between 1 and 170 degrees")
BAND = (-MAX_EMISSION, MAX_EMISSION, f"a number from 0 to {MAX_EMISSION:g}")  # < 0: Material's

PRIMITIVES = ("box", "sphere", "cylinder", "cone", "torus", "wedge", "pyramid")
BOOLEANS = ("union", "difference", "intersection")
NODE_KEYS = {"name", "material", "at", "rotate", *PRIMITIVES, *BOOLEANS}
TOP_KEYS = {"name", "description", "tolerance", "parameters", "materials", "camera",
            "enclosure", "objects", "mesh"}
MATERIAL_KEYS = ("reflectance", "emission", "transmittance")
CAMERA_KEYS = ("eye", "target", "up", "fov")
PRIMITIVE_FIELDS = {  # primitives written as tables: field -> kind of number
    "sphere": {"radius": SIZE},
    "cylinder": {"radius": SIZE, "height": SIZE},
    "cone": {"bottom_radius": RADIUS, "top_radius": RADIUS, "height": SIZE},
    "torus": {"major_radius": SIZE, "minor_radius": SIZE},
    "wedge": {"xsize": SIZE, "ysize": SIZE, "zsize": SIZE, "xmin": COORDINATE,
              "zmin": COORDINATE, "xmax": COORDINATE, "zmax": COORDINATE},
    "pyramid": {"base": SIZE, "height": SIZE},  # base = [x, y]
}


class _Short(reprlib.Repr):
    """reprs cut short; an integer too long to print (Python refuses beyond 4300 digits) by
    its size."""

    def repr_int(self, x, level):
        return f"<an integer of {x.bit_length()} bits>" if x.bit_length() > 256 else repr(x)


_SHOW = _Short()
_SHOW.maxstring = _SHOW.maxother = 60
_SHOW.maxlist = _SHOW.maxdict = 6


def _show(value) -> str:
    """A value as the message shows it: its repr, cut short if long."""
    return _SHOW.repr(value)


class _Reader:
    """Turns the parsed TOML into an Environment, reporting errors with their line."""

    def __init__(self, path: Path, text: str):
        self.path, self.text = path, TomlLines(text)
        self.params: dict = {}

    def fail(self, message: str, line: int):
        raise SceneFileError(f"{self.path}:{line}: {message}")

    def line(self, key: str, span: Span) -> int:
        """The line of ``key =`` in the table at ``span`` (its first line if not found)."""
        return self.text.key(key, span.start, span.stop) or span.start

    def table(self, parts: tuple, within: Span | None = None) -> Span:
        """Where the table ``parts`` is: at its [header], or inline at its ``key =`` line
        ``within`` a table (the top-level keys by default)."""
        header = self.text.header(parts) or self.text.header(parts, array=True)
        if header is not None:
            return Span(header, self.text.section_end(header), parts)
        within = within or Span(1, self.text.top_end())
        return Span(self.line(parts[-1], within), within.stop)

    # values ---------------------------------------------------------------------------
    def number(self, value, what: str, line: int, kind=COORDINATE) -> float:
        low, high, wanted = kind
        via = ""
        if isinstance(value, str):
            if value not in self.params:
                self.fail(f"{what} is {_show(value)}, which is neither a number nor a parameter "
                          f"(defined: {', '.join(self.params) or 'none'}); give a number, or "
                          "define it in [parameters]", line)
            via, value = f" (parameter {value!r})", self.params[value]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(f"{what} must be a number, got {_show(value)}; give {wanted}", line)
        if isinstance(value, float) and not math.isfinite(value):
            self.fail(f"{what} is {value}{via}; give a finite number: {wanted}", line)
        if not low <= value <= high:
            self.fail(f"{what} is {_show(value)}{via}, out of range; give {wanted}", line)
        return float(value)

    def vector(self, value, n: int, what: str, line: int, kind=COORDINATE) -> tuple:
        if not isinstance(value, list) or len(value) != n:
            self.fail(f"{what} must be a list of {n} numbers, got {_show(value)}", line)
        return tuple(self.number(v, f"{what}[{i}]", line, kind) for i, v in enumerate(value))

    def string(self, value, what: str, line: int) -> str:
        if not isinstance(value, str):
            self.fail(f"{what} must be a string in quotes, got {_show(value)}", line)
        return value

    def unknown(self, spec: dict, valid, what: str, span: Span):
        unknown = sorted(set(spec) - set(valid))
        if unknown:
            self.fail(f"{what}: unknown key {unknown[0]!r}; valid keys are "
                      f"{', '.join(sorted(valid))}", self.line(unknown[0], span))

    # sections ---------------------------------------------------------------------------
    def parameters(self, table, given: dict):
        span = self.table(("parameters",))
        if not isinstance(table, dict):
            self.fail(f"parameters must be a table of name = number, got {_show(table)}",
                      span.start)
        lines = {name: self.line(name, span) for name in table}
        for name, value in table.items():
            self.parameter(value, f"parameters.{name}", lines[name])
        bad = sorted(set(given) - set(table))
        if bad:
            self.fail(f"scene {self.path.stem!r} has no parameter {bad[0]!r}; its parameters "
                      f"are {', '.join(table) or 'none'} ([parameters] table)", span.start)
        for name, value in given.items():
            self.parameter(value, f"parameter {name!r} given to the scene (load_scene({name}=...)"
                           f" or -p {name}=...)", lines[name])
        self.params = {**table, **given}

    def parameter(self, value, what: str, line: int):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(f"{what} is {_show(value)}; a parameter stands for a number: give one", line)
        if (isinstance(value, float) and not math.isfinite(value)) or abs(value) > MAX_MAGNITUDE:
            self.fail(f"{what} is {_show(value)}; give a finite number within "
                      f"{MAX_MAGNITUDE:g}", line)

    def materials(self, table) -> dict[str, Material]:
        if table is None or table == {}:
            self.fail("the file defines no materials; add a [materials.NAME] table with a "
                      "reflectance (and, for a lamp, an emission)", 1)
        section = self.table(("materials",))
        if not isinstance(table, dict):
            self.fail(f"materials must be tables: write each as [materials.NAME], got "
                      f"{_show(table)}", section.start)
        out = {}
        for name, spec in table.items():
            span = self.table(("materials", name), section)
            what = f"materials.{name}"
            if not isinstance(spec, dict):
                self.fail(f"{what} must be a table of {', '.join(MATERIAL_KEYS)}, got "
                          f"{_show(spec)}", span.start)
            self.unknown(spec, MATERIAL_KEYS, what, span)
            values = {}
            for key, value in spec.items():
                at = self.line(key, span)
                if isinstance(value, list):
                    values[key] = self.vector(value, 3, f"{what}.{key}", at, BAND)
                else:
                    values[key] = (self.number(value, f"{what}.{key}", at, BAND),) * 3
            try:
                out[name] = Material(name, **values)
            except MaterialError as exc:
                self.fail(str(exc), span.start)
        return out

    def node(self, spec, materials, inherited, where: str, span: Span, depth: int = 1) -> Body:
        if depth > MAX_DEPTH:
            where = where if len(where) < 80 else f"{where[:40]}...{where[-30:]}"
            self.fail(f"{where}: the CSG tree is nested more than MAX_DEPTH = {MAX_DEPTH} levels "
                      "deep; flatten it (a union takes any number of nodes)", span.start)
        if not isinstance(spec, dict):
            self.fail(f"{where} must be a table with a primitive or a boolean, got {_show(spec)}",
                      span.start)
        unknown = sorted(set(spec) - NODE_KEYS)
        if unknown:
            self.fail(f"{where}: unknown key {unknown[0]!r}; a node has one of "
                      f"{', '.join(PRIMITIVES)} or {', '.join(BOOLEANS)}, and optionally name, "
                      "material, at, rotate", self.line(unknown[0], span))
        kinds = [k for k in (*PRIMITIVES, *BOOLEANS) if k in spec]
        if len(kinds) != 1:
            self.fail(f"{where} needs exactly one primitive or boolean, found "
                      f"{kinds or 'none'}", span.start)
        kind = kinds[0]
        material = inherited
        if "material" in spec:
            line = self.line("material", span)
            material = self.string(spec["material"], f"{where}.material", line)
            if material not in materials:
                self.fail(f"{where}: unknown material {material!r}; defined: "
                          f"{', '.join(materials)}", line)
        name = None
        if "name" in spec:
            name = self.string(spec["name"], f"{where}.name", self.line("name", span))
        line = self.line(kind, span)
        if line == span.start and span.parts is not None:  # maybe written as [parts.kind]
            line = (self.text.headers_between((*span.parts, kind), span.start, span.stop,
                                              array=False) or [line])[0]
        if kind in BOOLEANS:
            children = spec[kind]
            fewest = 1 if kind == "union" else 2
            if not isinstance(children, list) or len(children) < fewest:
                self.fail(f"{where}.{kind} needs a list of at least {fewest} nodes, got "
                          f"{_show(children)}", line)
            spans = self.children(kind, len(children), span)
            bodies = [self.node(child, materials, material, f"{where}.{kind}[{i}]", place,
                                depth + 1)
                      for i, (child, place) in enumerate(zip(children, spans))]
            combine = {"union": union, "difference": difference, "intersection": intersection}
            body = combine[kind](*bodies, name=name)
        else:
            if material is None:
                self.fail(f"{where}: no material; add material = \"NAME\" here or on a node "
                          "around it", line)
            shape = self.primitive(kind, spec[kind], f"{where}.{kind}", Span(line, span.stop))
            body = Body(shape, materials[material], name or kind)
        return self.place(body, spec, where, span)

    def children(self, key: str, count: int, span: Span) -> list[Span]:
        """Where each of the ``count`` nodes of the array ``key`` of the table at ``span`` is:
        written as [[parts.key]] tables, or inline."""
        if span.parts is not None:
            rows = self.text.headers_between((*span.parts, key), span.start, span.stop)
            if len(rows) == count:
                return [Span(row, self.text.section_end(row), (*span.parts, key))
                        for row in rows]
        line = self.line(key, span)
        places = self.text.elements(line, key, span.col if line == span.start else 0)
        if len(places) != count:
            return [Span(line, span.stop)] * count
        ends = [row + 1 for row, _ in places[1:]] + [span.stop]
        return [Span(row, end, None, col) for (row, col), end in zip(places, ends)]

    def primitive(self, kind: str, value, what: str, span: Span):
        import build123d as bd

        line = span.start
        if kind == "box":
            args = self.vector(value, 3, what, line, SIZE)
        elif kind == "sphere" and not isinstance(value, dict):
            args = (self.number(value, what, line, SIZE),)
        else:
            args = self.fields(kind, value, what, span)
        if kind == "cone":
            bottom, top, _ = args
            if abs(bottom - top) < MIN_SIZE or 0 < min(bottom, top) < MIN_SIZE:
                self.fail(f"{what}: bottom_radius {bottom} and top_radius {top} must differ, "
                          f"each 0 or at least {MIN_SIZE:g} (equal radii: write a cylinder)",
                          line)
        elif kind == "torus" and args[0] - args[1] < MIN_SIZE:
            self.fail(f"{what}: minor_radius {args[1]} must be smaller than major_radius "
                      f"{args[0]} (by {MIN_SIZE:g} at least)", line)
        elif kind == "wedge":
            field = dict(zip(PRIMITIVE_FIELDS["wedge"], args))
            for low, high in (("xmin", "xmax"), ("zmin", "zmax")):
                gap = field[high] - field[low]
                if gap < 0 or 0 < gap < MIN_SIZE:
                    self.fail(f"{what}: the top face runs from {low} to {high}, so {high} must "
                              f"be >= {low} (equal, or larger by {MIN_SIZE:g} at least); "
                              f"{high} - {low} is {gap:g}", line)
        build = {"box": bd.Box, "sphere": bd.Sphere, "cylinder": bd.Cylinder, "cone": bd.Cone,
                 "torus": bd.Torus, "wedge": bd.Wedge,
                 "pyramid": lambda base, height: pyramid(*base, height)}[kind]
        try:
            return build(*args)
        except Exception as exc:  # OpenCASCADE reports a shape it cannot make as bare exceptions
            self.fail(f"{what}: OpenCASCADE could not build it from {args} "
                      f"({type(exc).__name__}: {exc or 'no message'})", line)

    def fields(self, kind: str, value, what: str, span: Span) -> list:
        fields, line = PRIMITIVE_FIELDS[kind], span.start
        if not isinstance(value, dict):
            self.fail(f"{what} must be a table {{{', '.join(fields)}}}, got {_show(value)}", line)
        missing = [f for f in fields if f not in value]
        unknown = sorted(set(value) - set(fields))
        if missing or unknown:
            self.fail(f"{what}: needs {', '.join(fields)}" + (f"; unknown {unknown}" if unknown
                      else "") + (f"; missing {missing}" if missing else ""),
                      self.line(unknown[0], span) if unknown else line)
        args = []
        for field, kind_of in fields.items():
            at = self.line(field, span)
            if kind == "pyramid" and field == "base":
                args.append(self.vector(value[field], 2, f"{what}.base", at, SIZE))
            else:
                args.append(self.number(value[field], f"{what}.{field}", at, kind_of))
        return args

    def place(self, body: Body, spec, where: str, span: Span) -> Body:
        import build123d as bd

        for key, kind, location in (("rotate", ANGLE, bd.Rot), ("at", COORDINATE, bd.Pos)):
            if key in spec:
                vector = self.vector(spec[key], 3, f"{where}.{key}", self.line(key, span), kind)
                body = body.moved(location(*vector))
        return body

    def camera(self, spec) -> Camera:
        span = self.table(("camera",))
        if not isinstance(spec, dict):
            self.fail(f"camera must be a table ([camera] with {', '.join(CAMERA_KEYS)}), got "
                      f"{_show(spec)}", span.start)
        self.unknown(spec, CAMERA_KEYS, "camera", span)
        for key in ("eye", "target"):
            if key not in spec:
                self.fail(f"camera needs {key} = [x, y, z]", span.start)
        lines = {key: self.line(key, span) for key in CAMERA_KEYS}
        eye, target, up = (self.vector(spec.get(key, [0, 0, 1]), 3, f"camera.{key}", lines[key])
                           for key in ("eye", "target", "up"))
        fov = self.number(spec.get("fov", 50), "camera.fov", lines["fov"], FOV)
        view = [t - e for e, t in zip(eye, target)]
        if max(map(abs, view)) < MIN_SIZE:
            self.fail(f"camera.eye {eye} and camera.target {target} are the same point; move the "
                      "eye back", lines["target"])
        across = (view[1] * up[2] - view[2] * up[1], view[2] * up[0] - view[0] * up[2],
                  view[0] * up[1] - view[1] * up[0])
        if math.hypot(*across) <= 1e-9 * math.hypot(*view) * math.hypot(*up):
            self.fail(f"camera.up {up} is zero or along the line of sight from eye to target; "
                      "give a direction across it, e.g. [0, 0, 1] for a camera that does not "
                      "look straight up or down", lines["up"])
        try:
            return Camera(eye=eye, target=target, up=up, fov=fov)
        except SceneError as exc:
            self.fail(str(exc), span.start)

    def mesh_environment(self, data, materials, name, description, tolerance, top):
        """``mesh = "FILE"``: the scene is the mesh or STEP file (relative to this one), its
        groups taking the materials of the same names (:func:`prosim.scene.from_mesh`)."""
        line = self.line("mesh", top)
        for key in ("enclosure", "objects"):
            if key in data:
                self.fail(f"give mesh = {_show(data['mesh'])} or [{key}], not both: the mesh file "
                          "is the whole scene", self.table((key,)).start)
        file = self.string(data["mesh"], "mesh", line)
        camera = self.camera(data["camera"]) if "camera" in data else None
        try:
            environment = from_mesh(self.path.parent / file, materials, name=name, camera=camera,
                                    tolerance=tolerance)
        except SceneError as exc:
            self.fail(f"mesh = {file!r}: {exc}", line)
        environment.description = description or environment.description
        environment.parameters = self.params
        return environment

    def environment(self, data: dict, params: dict, text: str) -> Environment:
        if not data:
            self.fail("the file is empty: a scene needs [materials.NAME] tables and an "
                      "[enclosure] (see prosim.scene.toml_format)", 1)
        top = Span(1, self.text.top_end())
        unknown = sorted(set(data) - TOP_KEYS)
        if unknown:  # written as a top-level key, or as the first part of a [header]
            line = self.text.key(unknown[0], 1, top.stop) or next(
                (n for n in self.text.starts if self.text.header_at[n][:1] == (unknown[0],)), 1)
            self.fail(f"unknown top-level key {unknown[0]!r}; valid keys: "
                      f"{', '.join(sorted(TOP_KEYS))}", line)
        lines = {key: self.line(key, top) for key in ("name", "description", "tolerance")}
        self.parameters(data.get("parameters", {}), params)
        name = self.string(data.get("name", self.path.stem), "name", lines["name"])
        description = self.string(data.get("description", ""), "description",
                                  lines["description"]) or _first_comment(text)
        tolerance = self.number(data.get("tolerance", 0.01), "tolerance", lines["tolerance"],
                                TOLERANCE)
        materials = self.materials(data.get("materials"))
        if "mesh" in data:
            return self.mesh_environment(data, materials, name, description, tolerance, top)
        if "enclosure" not in data:
            self.fail("the file has no [enclosure] table (the room whose inside is the scene)", 1)
        enclosure = self.node(data["enclosure"], materials, None, "enclosure",
                              self.table(("enclosure",)))
        specs = data.get("objects", [])
        if not isinstance(specs, list):
            self.fail(f"objects must be an array of tables: write each as [[objects]], got "
                      f"{_show(specs)}", self.table(("objects",)).start)
        spans = self.children("objects", len(specs), Span(1, self.text.end, ()))
        objects = [self.node(spec, materials, None, f"objects[{k}]", place)
                   for k, (spec, place) in enumerate(zip(specs, spans))]
        camera = self.camera(data["camera"]) if "camera" in data else None
        return Environment(enclosure=enclosure, objects=objects, camera=camera,
                           tolerance=tolerance, name=name, description=description,
                           parameters=self.params)


def environment_from_toml(path, **params) -> Environment:
    """Read a TOML scene file into an Environment (see the module docstring for the format).

    Parameters
    ----------
    path : str or Path
    **params
        Values for the file's [parameters]: finite numbers.

    Returns
    -------
    Environment
        Its primitives built by build123d, its booleans not yet evaluated.

    Raises
    ------
    SceneFileError
        For anything wrong in the file or the parameters, with ``file:line`` first.
    """
    path = Path(path)
    text = _read(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        match = re.search(r"line (\d+)", str(exc))
        line = match.group(1) if match else text.rstrip("\n").count("\n") + 1  # "at end of doc"
        raise SceneFileError(f"{path}:{line}: not valid TOML: {exc}") from None
    except ValueError as exc:  # Python's own limit on integer literals: 4300 digits
        long = re.search(r"[0-9_]{4300}", text)
        line = text.count("\n", 0, long.start()) + 1 if long else 1
        raise SceneFileError(f"{path}:{line}: not a number PROSIM can read: {exc}") from None
    except RecursionError:
        raise SceneFileError(f"{path}:{_deepest(text)}: arrays or inline tables are nested too "
                             f"deeply for the TOML parser; a scene nests at most {MAX_DEPTH} "
                             "levels") from None
    return _Reader(path, text).environment(data, params, text)


def _read(path: Path) -> str:
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise SceneFileError(f"{path}:1: cannot read the scene file: "
                             f"{exc.strerror or exc}") from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        raise SceneFileError(f"{path}:{line}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at "
                             f"offset {exc.start}); a scene file is plain text: save it as "
                             "UTF-8") from None


def _deepest(text: str) -> int:
    """The first line where brackets nest more than MAX_DEPTH deep (strings not skipped: it
    only points the reader at the place)."""
    depth = 0
    for number, line in enumerate(text.split("\n"), 1):
        for bracket in re.findall(r"[][{}]", line):
            depth += 1 if bracket in "[{" else -1
            if depth > MAX_DEPTH:
                return number
    return 1


def _first_comment(text: str) -> str:
    for line in text.splitlines():
        if line.startswith("#"):
            return line.lstrip("# ").strip()
    return ""
