"""The closed environment: the air inside an enclosure, around the objects in it.

The radiosity method needs a closed environment. PROSIM builds it as one solid, the *air*:

    air = enclosure - (object_1 | object_2 | ...)

and takes the air's boundary with its normals turned to point into the air. So the enclosure's
surfaces face inward and the objects' outward, and surfaces in contact (a box standing on the
floor, a lamp on a table) leave nothing hidden behind: the footprint is neither on the floor nor
on the box, because it is not on the boundary of the air.

Thin sheets (:class:`~prosim.scene.Sheet`) take no part in the booleans: they are added
inside the air as they are, and must lie in it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping, Sequence

import numpy as np

from ..errors import SceneError
from ..materials import Material
from ..records import Camera, Scene
from .csg import Body, FaceTable, to_manifold
from .sheet import Sheet, winding_numbers
from .tessellate import tessellate_sheet


@dataclass
class Environment:
    """What a scene script returns: an enclosure, the objects inside, a camera, a tolerance.

    Parameters
    ----------
    enclosure : Body
        The room: its inside is the environment.
    objects : sequence of Body or Sheet
        Things in the room. Overlapping bodies are united; parts outside the room are cut off.
        Sheets must lie in the air (inside the room, outside every body).
    camera : Camera, optional
        The default view; if omitted, one is placed inside the enclosure looking at its centre.
    tolerance : float
        Chordal tolerance (scene units) for faceting curved surfaces.
    name : str
    """

    enclosure: Body
    objects: Sequence[Body] = ()
    camera: Camera | None = None
    tolerance: float = 0.01
    name: str = "scene"
    description: str = ""
    parameters: Mapping = field(default_factory=dict)

    def build(self, source: str = "procedural") -> Scene:
        """Evaluate the CSG, check the result, and return the Scene record."""
        import manifold3d as mf

        if not isinstance(self.enclosure, Body):
            raise SceneError(f"scene {self.name!r}: enclosure must be a Body, got {self.enclosure!r}")
        objects = list(self.objects)
        for k, obj in enumerate(objects):
            if not isinstance(obj, (Body, Sheet)):
                raise SceneError(f"scene {self.name!r}: objects[{k}] is {obj!r}, not a Body or "
                                 "Sheet; wrap build123d shapes as Body(shape, material)")
        if isinstance(self.tolerance, bool) or not isinstance(self.tolerance, (int, float)) \
                or not (np.isfinite(self.tolerance) and self.tolerance > 0):
            raise SceneError(f"scene {self.name!r}: tolerance is {self.tolerance!r}; use a small "
                             "positive length such as 0.01")
        table = FaceTable(face_leaf=[], leaves=[], face_material=[])
        enclosure = to_manifold(self.enclosure, self.tolerance, table)
        object_manifolds = [to_manifold(obj, self.tolerance, table) for obj in objects
                            if isinstance(obj, Body)]
        sheets = [(obj, tessellate_sheet(obj.shape, self.tolerance, obj.name),
                   table.add(obj, len(obj.shape.faces()))) for obj in objects
                  if isinstance(obj, Sheet)]
        leaf_object = _leaf_owner(self.enclosure, objects, table)
        air = enclosure
        if object_manifolds:
            air = enclosure - mf.Manifold.batch_boolean(object_manifolds, mf.OpType.Add)
        mesh = air.to_mesh64()
        vertices = np.asarray(mesh.vert_properties)[:, :3].astype(float)
        triangles = np.asarray(mesh.tri_verts).astype(np.int64)[:, ::-1]  # into the air
        face = np.asarray(mesh.face_id).astype(np.int64)
        if len(triangles) == 0:
            raise SceneError(f"scene {self.name!r}: the objects fill the whole enclosure, so there "
                             "is no air left; make the enclosure larger or the objects smaller")
        sheet = np.zeros(len(triangles), bool)
        for obj, (v, t, f), start in sheets:
            _check_in_air(obj, v, t, vertices, triangles, self.name)
            triangles = np.concatenate([triangles, t + len(vertices)])
            vertices = np.concatenate([vertices, v])
            face = np.concatenate([face, f + start])
            sheet = np.concatenate([sheet, np.ones(len(t), bool)])
        # zero-area slivers along coplanar contacts are kept: dropping them would open the
        # surface; make_patches folds them into the planar region they lie in.
        materials: list[Material] = []
        for material in table.face_material:
            same = [m for m in materials if m.name == material.name]
            if same and same[0] != material:
                raise SceneError(f"scene {self.name!r}: two different materials are named "
                                 f"{material.name!r} ({same[0]} and {material}); "
                                 "give them different names")
            if not same:
                materials.append(material)
        names = [m.name for m in materials]
        face_leaf = np.array(table.face_leaf)
        face_material = np.array([names.index(m.name) for m in table.face_material])
        triangle_material = face_material[face]
        # keep only the materials that some visible surface uses, in first-use order
        used = list(dict.fromkeys(np.unique(triangle_material).tolist()))
        remap = np.full(len(materials), -1)
        remap[used] = np.arange(len(used))
        triangle_material = remap[triangle_material]
        materials = [materials[k] for k in used]

        seen_owner = set(leaf_object[face_leaf[face]])
        for k, obj in enumerate(objects):
            if k not in seen_owner:
                raise SceneError(f"scene {self.name!r}: object {obj.name!r} leaves no visible "
                                 "surface: it lies outside the enclosure or inside another object; "
                                 "move it into the room or remove it")
        if -1 not in seen_owner:
            raise SceneError(f"scene {self.name!r}: no surface of the enclosure is visible")
        if not any(materials[m].is_emitter for m in np.unique(triangle_material)):
            raise SceneError(f"scene {self.name!r} has no emitter: no visible surface has a material "
                             "with emission > 0; give a light a material such as "
                             "Material('light', emission=(10, 10, 10))")
        camera = self.camera or default_camera(vertices)
        return Scene(name=self.name, vertices=vertices, triangles=triangles,
                     triangle_material=triangle_material, triangle_face=face,
                     face_solid=face_leaf, solid_names=tuple(l.name for l in table.leaves),
                     materials=tuple(materials), camera=camera, tolerance=float(self.tolerance),
                     source=source, parameters=dict(self.parameters), triangle_sheet=sheet)


def _check_in_air(sheet: Sheet, v, t, air_vertices, air_triangles, scene: str) -> None:
    """Every facet centre of the sheet strictly inside the air, no corner outside it."""
    # the air's triangles face into the air: reversed, they face out of it (winding +1 inside)
    centres = winding_numbers(v[t].mean(axis=1), air_vertices, air_triangles[:, ::-1])
    corners = winding_numbers(v, air_vertices, air_triangles[:, ::-1])
    bad = np.flatnonzero(centres < 0.75)
    # a corner may lie on the room's boundary: on a wall (winding 1/2), along the edge of a
    # box room (1/4, up to rounding, which once refused a sheet across a room) or at its
    # corner (1/8); below that it is outside
    if len(bad) or corners.min() < 0.125 - 1e-6:
        where = v[t[bad[0]]].mean(axis=0) if len(bad) else v[np.argmin(corners)]
        raise SceneError(f"scene {scene!r}: sheet {sheet.name!r} is not in the air: near "
                         f"{np.round(where, 6).tolist()} it lies inside a body, outside the room "
                         "or on a surface; move it into the open space of the room")


def _leaf_owner(enclosure: Body, objects: Sequence[Body], table: FaceTable) -> np.ndarray:
    """(leaves,) int: which top-level object each leaf belongs to (-1: the enclosure)."""
    owner = {id(leaf): -1 for leaf in enclosure.leaves()}
    for k, obj in enumerate(objects):
        owner.update({id(leaf): k for leaf in obj.leaves()})
    return np.array([owner[id(leaf)] for leaf in table.leaves])


def default_camera(vertices: np.ndarray) -> Camera:
    """A view from near the front wall, at two thirds of the height, towards the centre."""
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    centre = (lo + hi) / 2
    size = hi - lo
    eye = centre + np.array([0.0, -0.45 * size[1], 0.15 * size[2]])
    return Camera(eye=tuple(eye), target=tuple(centre), up=(0, 0, 1), fov=60.0)
