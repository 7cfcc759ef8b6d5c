"""Scenes from mesh and CAD files: STL, OBJ (with its material groups), PLY, glTF, STEP.

:func:`from_mesh` reads a file (trimesh for the meshes, build123d for STEP) or takes a
``trimesh.Trimesh`` / ``trimesh.Scene``, and returns an :class:`Environment` like any
scene script's, so the same checks and the same contact removal apply:

- the model falls into its connected parts (triangles joined by shared vertices; for STEP,
  its solids), each of which must be closed;
- the part with the largest volume is the enclosure (its inside is the air), the others
  the objects in it; where they touch the enclosure or each other, the booleans remove
  the hidden contact, as for a box standing on a floor;
- each triangle keeps its *group*: an OBJ's material (``usemtl``), a glTF or a trimesh
  Scene's geometry name, the file's stem for STL and PLY, a STEP solid's label or its
  number. ``materials`` gives each group a :class:`~prosim.Material` (one Material for all,
  or a mapping from group name; a name the mapping lacks is an error listing the groups).
"""
from __future__ import annotations

from pathlib import Path
from typing import Mapping

import numpy as np

from ..errors import SceneError
from ..materials import Material
from .csg import Body, TriangleMesh
from .environment import Environment

MESH_SUFFIXES = (".stl", ".obj", ".ply", ".glb", ".gltf", ".off")
STEP_SUFFIXES = (".step", ".stp")


def from_mesh(source, materials: Material | Mapping[str, Material], name: str | None = None,
              camera=None, tolerance: float = 0.01) -> Environment:
    """An Environment from a mesh or STEP file, or a trimesh object (see the module
    docstring).

    Parameters
    ----------
    source : str, Path, trimesh.Trimesh or trimesh.Scene
    materials : Material or mapping of group name to Material
    name : str, optional
        The scene's name; default the file's stem (``"mesh"`` for a trimesh object).
    camera : Camera, optional
    tolerance : float
        Chordal tolerance for a STEP file's curved faces (scene units).
    """
    label = name or (Path(source).stem if isinstance(source, (str, Path)) else "mesh")
    if isinstance(source, (str, Path)) and Path(source).suffix.lower() in STEP_SUFFIXES:
        parts = _step_parts(Path(source))
        bodies = [Body(solid, _material(materials, [group], label)[0], group)
                  for group, solid in parts]
        volumes = [abs(solid.volume) for _, solid in parts]
    else:
        bodies, volumes = _mesh_bodies(groups(source, label), materials, label)
    order = np.argsort(volumes)[::-1]
    return Environment(enclosure=bodies[order[0]], objects=[bodies[k] for k in order[1:]],
                       camera=camera, tolerance=tolerance, name=label,
                       description=f"from {source if isinstance(source, (str, Path)) else label}")


def mtl_materials(path) -> dict[str, Material]:
    """The materials an OBJ file's ``mtllib`` libraries give its groups: ``Kd`` as the
    reflectance, ``Ke`` (where above zero) as the emission, per band; read by trimesh's MTL
    parser from the text, at full precision (a loaded mesh keeps Kd only as 8-bit colour).
    Transmission (``Tf``, ``d``) is not read: a group that should transmit needs a TOML
    scene. Groups without ``Kd``, or libraries that are missing, give no entry."""
    from trimesh.exchange.obj import parse_mtl

    path = Path(path)
    found = {}
    for line in path.read_text(errors="replace").splitlines():
        if line.split()[:1] != ["mtllib"]:
            continue
        library = path.parent / line.split(None, 1)[1].strip()
        if not library.is_file():
            continue
        for name, entry in parse_mtl(library.read_text(errors="replace")).items():
            kd = entry.get("kd")
            if kd is None:
                continue
            ke = [float(x) for x in entry.get("ke", [0.0])]
            found[name] = Material(name, reflectance=kd,
                                   emission=ke if max(ke) > 0 else 0.0)
    return found


def groups(source, label: str) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """(group name, vertices (v, 3), triangles (t, 3)) per group, transforms applied."""
    import trimesh

    if isinstance(source, (str, Path)):
        path = Path(source)
        if path.suffix.lower() not in MESH_SUFFIXES:
            raise SceneError(f"{path}: not a mesh or STEP file PROSIM reads; give one of "
                             f"{', '.join(MESH_SUFFIXES + STEP_SUFFIXES)}")
        if not path.is_file():
            raise SceneError(f"{path}: no such file")
        try:
            source = trimesh.load(path, force="scene", process=False)
        except Exception as exc:           # trimesh raises many kinds on a bad file
            raise SceneError(f"{path}: trimesh cannot read it ({exc})") from None
        label = path.stem
    if isinstance(source, trimesh.Trimesh):
        source = trimesh.Scene({label: source})
    if not isinstance(source, trimesh.Scene):
        raise SceneError(f"from_mesh takes a file path, a trimesh.Trimesh or a trimesh.Scene; "
                         f"got {type(source).__name__}")
    found = []
    for node in source.graph.nodes_geometry:
        transform, geometry = source.graph[node]
        mesh = source.geometry[geometry]
        if not isinstance(mesh, trimesh.Trimesh) or not len(mesh.faces):
            continue                                     # points and lines bound nothing
        material = getattr(getattr(mesh.visual, "material", None), "name", None)
        vertices = trimesh.transform_points(np.asarray(mesh.vertices, float), transform)
        found.append((material or str(geometry), vertices, np.asarray(mesh.faces, np.int64)))
    if not found:
        raise SceneError(f"{label}: the file has no triangles")
    return found


def _mesh_bodies(parts, materials, label: str):
    """A Body per connected part of the groups' triangles, and each part's volume."""
    import trimesh

    names = list(dict.fromkeys(name for name, _, _ in parts))
    found = _material(materials, names, label)
    vertices = np.concatenate([v for _, v, _ in parts])
    offsets = np.cumsum([0] + [len(v) for _, v, _ in parts])
    triangles = np.concatenate([t + offsets[k] for k, (_, _, t) in enumerate(parts)])
    group = np.concatenate([np.full(len(t), names.index(g)) for g, _, t in parts])
    merged = trimesh.Trimesh(vertices, triangles, process=False)
    merged.merge_vertices(merge_tex=True, merge_norm=True)
    vertices, triangles = np.asarray(merged.vertices), np.asarray(merged.faces)
    part = trimesh.graph.connected_component_labels(
        trimesh.graph.face_adjacency(triangles), node_count=len(triangles))
    bodies, volumes = [], []
    for k in np.unique(part):                 # the model's parts: a handful
        mine = part == k
        used = np.unique(triangles[mine])
        local = np.searchsorted(used, triangles[mine])
        kinds = np.unique(group[mine])
        shape = TriangleMesh(vertices[used], local, np.searchsorted(kinds, group[mine]),
                             tuple(names[j] for j in kinds))
        body = Body(shape, found[kinds[0]], f"{label} part {k}")
        body.face_materials = {i: found[j] for i, j in enumerate(kinds)}
        bodies.append(body)
        v = shape.vertices[shape.triangles]
        volumes.append(abs(np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2])).sum()) / 6)
    return bodies, volumes


def _material(materials, names: list[str], label: str) -> list[Material]:
    """The Material of each group name."""
    if isinstance(materials, Material):
        return [materials] * len(names)
    if not isinstance(materials, Mapping):
        raise SceneError(f"{label}: materials must be a prosim Material or a mapping from "
                         f"group name to Material; got {type(materials).__name__}")
    missing = [n for n in names if n not in materials]
    if missing:
        raise SceneError(f"{label}: no material for the groups {missing}; the model's groups "
                         f"are {names} (give each one: materials={{name: Material(...)}} "
                         "from Python, a [materials.NAME] table in a TOML scene)")
    for n in names:
        if not isinstance(materials[n], Material):
            raise SceneError(f"{label}: the material for {n!r} is {materials[n]!r}, not a "
                             "prosim Material")
    return [materials[n] for n in names]


def _step_parts(path: Path) -> list[tuple[str, object]]:
    """(label, build123d Solid) for each solid of a STEP file."""
    import build123d as bd

    if not path.is_file():
        raise SceneError(f"{path}: no such file")
    try:
        shape = bd.import_step(str(path))
    except Exception as exc:              # OpenCASCADE's reader raises its own kinds
        raise SceneError(f"{path}: cannot read it as STEP ({exc})") from None
    solids = shape.solids()
    if not solids:
        raise SceneError(f"{path}: the STEP file holds no solid")
    return [(getattr(s, "label", "") or f"solid {k}", s) for k, s in enumerate(solids)]
