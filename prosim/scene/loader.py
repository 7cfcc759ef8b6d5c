"""``load_scene``: a scene name from scenes/, or a path to a .py or .toml scene file."""
from __future__ import annotations

import importlib.util
import inspect
import os
import traceback
from pathlib import Path

from ..errors import SceneError
from ..records import Scene
from .environment import Environment
from .meshes import MESH_SUFFIXES, STEP_SUFFIXES, from_mesh, groups, mtl_materials
from .toml_format import environment_from_toml

SCENES_DIR = Path(__file__).resolve().parents[2] / "scenes"


def scene_dirs() -> list[Path]:
    """Folders searched for scene names: $PROSIM_SCENES (os.pathsep-separated), then scenes/."""
    extra = [Path(p) for p in os.environ.get("PROSIM_SCENES", "").split(os.pathsep) if p]
    return extra + [SCENES_DIR]


def available_scenes() -> dict[str, Path]:
    """Scene name -> file, for every .py / .toml file in the scene folders."""
    found: dict[str, Path] = {}
    for folder in scene_dirs():
        if folder.is_dir():
            for path in sorted(folder.iterdir()):
                if path.suffix in (".py", ".toml") and not path.name.startswith("_"):
                    found.setdefault(path.stem, path)
    return found


def describe(path: Path) -> str:
    """The first line of a scene file's docstring or leading comment."""
    text = path.read_text(encoding="utf-8")
    if path.suffix == ".py":
        import ast
        doc = ast.get_docstring(ast.parse(text)) or ""
        return doc.strip().splitlines()[0] if doc.strip() else ""
    for line in text.splitlines():
        if line.startswith("#"):
            return line.lstrip("# ").strip()
    return ""


def resolve(name_or_path) -> Path:
    path = Path(name_or_path)
    if path.suffix in (".py", ".toml") or path.exists():
        if not path.is_file():
            raise SceneError(f"scene file {str(path)!r} does not exist")
        if path.suffix.lower() not in (".py", ".toml") + MESH_SUFFIXES + STEP_SUFFIXES:
            raise SceneError(f"scene file {str(path)!r}: PROSIM reads .py and .toml scene "
                             "files, and meshes through them (mesh = \"file.obj\")")
        return path
    scenes = available_scenes()
    if str(name_or_path) not in scenes:
        import difflib
        close = difflib.get_close_matches(str(name_or_path), scenes, n=1)
        hint = f" Did you mean {close[0]!r}?" if close else ""
        raise SceneError(f"unknown scene {str(name_or_path)!r}.{hint} Known scenes: "
                         f"{', '.join(scenes)} (see `prosim scenes`), or give a path to a .py "
                         "or .toml file")
    return scenes[str(name_or_path)]


def _model(path: Path, params) -> Environment:
    """A mesh file run as a scene: an OBJ whose MTL gives every group a Kd; any other
    model is an error naming its groups and the TOML scene that gives them materials."""
    if params:
        raise SceneError(f"{path.name} is a model, which takes no parameters; got "
                         f"{sorted(params)}")
    named = mtl_materials(path) if path.suffix.lower() == ".obj" else {}
    names = _group_names(path)
    if named and path.suffix.lower() == ".obj":
        wanted = list(dict.fromkeys(g for g, _, _ in groups(path, path.stem)))
        if all(g in named for g in wanted):
            return from_mesh(path, {g: named[g] for g in wanted})
        names += f" (its MTL gives no Kd for {[g for g in wanted if g not in named]})"
    raise SceneError(f"{path} is a model without materials: write a .toml scene beside it "
                     f"with mesh = {path.name!r} and a [materials.NAME] table for each of its "
                     f"groups ({names}), and run that (prosim.scene.from_mesh does the same "
                     "from Python; an OBJ whose MTL gives every group a Kd runs as it is)")


def _group_names(path: Path) -> str:
    """The groups of a mesh file, for the message that asks for their materials."""
    if path.suffix.lower() in STEP_SUFFIXES:
        return "its solids, by label"
    try:
        return ", ".join(repr(n) for n in dict.fromkeys(g for g, _, _ in groups(path, path.stem)))
    except SceneError as exc:
        return f"it cannot be read: {exc}"


def load_environment(name_or_path, **params) -> Environment:
    """Run a scene file and return its Environment (before the booleans are evaluated)."""
    path = resolve(name_or_path)
    if path.suffix == ".toml":
        return environment_from_toml(path, **params)
    if path.suffix.lower() in MESH_SUFFIXES + STEP_SUFFIXES:
        return _model(path, params)
    spec = importlib.util.spec_from_file_location(f"prosim_scene_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(module)
    except Exception as exc:
        raise SceneError(f"scene script {path} failed while loading: {_where(exc, path)}") from exc
    function = getattr(module, "scene", None)
    if not callable(function):
        raise SceneError(f"scene script {path} defines no function scene(**params); add one that "
                         "returns prosim.scene.Environment(...)")
    signature = inspect.signature(function)
    try:
        signature.bind(**params)
    except TypeError:
        accepted = [p for p in signature.parameters if p != "kwargs"]
        raise SceneError(f"scene {path.stem!r} takes the parameters {accepted or 'none'}; got "
                         f"{sorted(params)}") from None
    try:
        environment = function(**params)
    except Exception as exc:
        raise SceneError(f"scene script {path} raised {_where(exc, path)}") from exc
    if not isinstance(environment, Environment):
        raise SceneError(f"scene script {path}: scene() returned {type(environment).__name__}, "
                         "not prosim.scene.Environment; return Environment(enclosure=..., "
                         "objects=[...])")
    if environment.name == "scene":
        environment.name = path.stem
    bound = signature.bind(**params)
    bound.apply_defaults()
    environment.parameters = {**bound.arguments, **environment.parameters}
    return environment


def load_scene(name_or_path, **params) -> Scene:
    """Load a scene by name (see ``prosim scenes``) or from a .py / .toml file.

    Parameters
    ----------
    name_or_path : str or Path
    **params
        Passed to the script's ``scene(**params)`` (or to the TOML file's [parameters]).

    Returns
    -------
    Scene
    """
    environment = load_environment(name_or_path, **params)
    return environment.build(source=str(resolve(name_or_path)))


def _where(exc: Exception, path: Path) -> str:
    """'ValueError: msg (line N)' with the line in the script where it happened."""
    line = ""
    for frame in reversed(traceback.extract_tb(exc.__traceback__)):
        if Path(frame.filename).resolve() == path.resolve():
            line = f" (line {frame.lineno}: {frame.line})"
            break
    text = str(exc).strip()
    if not text and type(exc).__module__.startswith("OCP"):
        # OpenCascade's exceptions often carry no message at all
        text = ("OpenCascade could not build the shape there, with no message; a dimension "
                "of zero, or an outline that crosses itself, is the usual cause")
    return f"{type(exc).__name__}: {text}{line}"
