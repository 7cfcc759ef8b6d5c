"""Constructive solid geometry on material-tagged build123d solids, evaluated by manifold3d.

A :class:`Body` is a node of a CSG tree: a leaf holds one build123d solid and its
:class:`~prosim.Material`; an inner node is a union (``a | b``), difference (``a - b``) or
intersection (``a & b``) of bodies. build123d builds and places the primitives (Box,
Cylinder, Sphere, Cone, Torus, Wedge, :func:`pyramid`, with Pos/Rot/Location); the booleans
are evaluated by manifold3d on the faceted solids, which is fast and always gives a closed
(manifold) result.

The material rule
-----------------
Every face of a boolean's result lies on the surface of exactly one primitive, and keeps that
primitive's material. In ``a - b`` the walls of the cut lie on ``b``'s surface, so they take
``b``'s material: to give a drilled hole the material of the body it was drilled in, tag the
tool with the body's material. manifold3d carries the information through every boolean as the
per-triangle ``face_id`` we give each B-rep face of each primitive.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Iterator

import numpy as np

from ..errors import SceneError
from ..materials import Material
from .tessellate import check_watertight, tessellate


@dataclass(frozen=True)
class TriangleMesh:
    """A closed triangle mesh as a CSG leaf's shape (:func:`prosim.scene.from_mesh` makes
    them): its triangles in groups, each group one "face" of the leaf for the material rule
    (``Body.face_materials`` by group index).

    Attributes
    ----------
    vertices : (v, 3) float
    triangles : (t, 3) int
    group : (t,) int
        Each triangle's group, 0 .. len(group_names) - 1.
    group_names : tuple of str
    """

    vertices: np.ndarray
    triangles: np.ndarray
    group: np.ndarray
    group_names: tuple

    def faces(self) -> list:
        """One entry per group (what ``len(shape.faces())`` counts for a build123d solid)."""
        return list(self.group_names)


class Body:
    """A material-tagged solid, or a boolean of bodies.

    Parameters
    ----------
    shape : build123d Solid, Part or Compound of solids, or a TriangleMesh
    material : Material
    name : str, optional
        Shown in reports and error messages; defaults to the shape's class name.
    """

    def __init__(self, shape, material: Material, name: str | None = None):
        if isinstance(shape, Body):
            raise SceneError("Body(shape, ...) takes a build123d shape; to rename or repaint a "
                             "body use body.named(...) or body.painted(...)")
        if not isinstance(shape, TriangleMesh) and (not hasattr(shape, "faces") or
                                                    not hasattr(shape, "wrapped")):
            raise SceneError(f"Body {name!r}: {shape!r} is not a build123d shape; build it with "
                             "build123d, e.g. Box(1, 1, 1)")
        if not isinstance(material, Material):
            raise SceneError(f"Body {name!r}: material must be a prosim Material, got {material!r}")
        self.shape = shape
        self.material = material
        self.name = name or type(shape).__name__.lower()
        self.op: str | None = None
        self.children: tuple[Body, ...] = ()
        self.face_materials: dict[int, Material] = {}  # index in shape.faces() -> material

    @classmethod
    def _combine(cls, op: str, children, name: str | None = None) -> "Body":
        children = tuple(children)
        for child in children:
            if not isinstance(child, Body):
                raise SceneError(f"{op} of bodies got {child!r}; wrap build123d shapes as "
                                 "Body(shape, material)")
        node = cls.__new__(cls)
        node.shape, node.material = None, None
        node.op, node.children = op, children
        node.name = name or f"{op}({', '.join(c.name for c in children)})"
        return node

    # booleans ------------------------------------------------------------------------
    def __or__(self, other: "Body") -> "Body":
        return union(self, other)

    __add__ = __or__

    def __sub__(self, other: "Body") -> "Body":
        return difference(self, other)

    def __and__(self, other: "Body") -> "Body":
        return intersection(self, other)

    # placement and tagging -----------------------------------------------------------
    def _leaf_copy(self, shape=None, material=None, name=None) -> "Body":
        copy = Body(self.shape if shape is None else shape, material or self.material,
                    name or self.name)
        copy.face_materials = dict(self.face_materials)
        return copy

    def moved(self, location) -> "Body":
        """The same body placed by a build123d Location (Pos, Rot or their product)."""
        if self.op is None:
            if isinstance(self.shape, TriangleMesh):
                raise SceneError(f"Body {self.name!r} is a mesh: place it in the mesh file (or "
                                 "with trimesh's apply_transform) before from_mesh")
            return self._leaf_copy(shape=location * self.shape)
        return Body._combine(self.op, [c.moved(location) for c in self.children], self.name)

    def named(self, name: str) -> "Body":
        if self.op is None:
            return self._leaf_copy(name=name)
        return Body._combine(self.op, self.children, name)

    def painted(self, material: Material) -> "Body":
        """The same geometry with every face of every primitive tagged ``material``."""
        if self.op is None:
            return Body(self.shape, material, self.name)
        return Body._combine(self.op, [c.painted(material) for c in self.children], self.name)

    def paint(self, faces, material: Material) -> "Body":
        """The same primitive with some of its faces in another material.

        ``faces`` are build123d faces of this body's shape, picked with its selectors, e.g.
        ``room.paint(box.faces().sort_by(Axis.Z)[0], FLOOR)`` for the floor of a room box.
        (Use this rather than a slab flush against the wall: coplanar contact between
        different solids has no well-defined owner in a boolean.)
        """
        if self.op is not None:
            raise SceneError(f"paint() applies to a primitive body; {self.name!r} is a {self.op}: "
                             "paint its primitives before combining them")
        if not isinstance(material, Material):
            raise SceneError(f"Body {self.name!r}: paint() needs a prosim Material, got {material!r}")
        if hasattr(faces, "wrapped"):
            faces = [faces]
        own = self.shape.faces()
        copy = self._leaf_copy()
        for face in faces:
            matches = [k for k, f in enumerate(own) if f.wrapped.IsSame(face.wrapped)]
            if not matches:
                raise SceneError(f"Body {self.name!r}: a face given to paint() is not a face of "
                                 "its shape; select it from this body's shape (body.shape.faces())")
            copy.face_materials[matches[0]] = material
        return copy

    def leaves(self) -> Iterator["Body"]:
        if self.op is None:
            yield self
        else:
            for child in self.children:
                yield from child.leaves()

    def __repr__(self) -> str:
        if self.op is None:
            return f"Body({self.name!r}, material={self.material.name!r})"
        return f"Body({self.name!r}: {self.op} of {len(self.children)})"


def union(*bodies: Body, name: str | None = None) -> Body:
    return Body._combine("union", bodies, name)


def difference(body: Body, *tools: Body, name: str | None = None) -> Body:
    """``body`` with every tool removed."""
    return Body._combine("difference", (body,) + tools, name)


def intersection(*bodies: Body, name: str | None = None) -> Body:
    return Body._combine("intersection", bodies, name)


def pyramid(base_x: float, base_y: float, height: float):
    """A build123d solid: rectangular base centred at the origin on z = 0, apex at z = height."""
    import build123d as bd

    if min(base_x, base_y, height) <= 0:
        raise SceneError(f"pyramid({base_x}, {base_y}, {height}): all sizes must be > 0")
    x, y = base_x / 2, base_y / 2
    base = [(-x, -y, 0), (x, -y, 0), (x, y, 0), (-x, y, 0)]
    apex = (0, 0, height)
    faces = [bd.Face(bd.Wire.make_polygon([base[i], base[(i + 1) % 4], apex], close=True))
             for i in range(4)]
    faces.append(bd.Face(bd.Wire.make_polygon(base[::-1], close=True)))
    return bd.Solid(bd.Shell(faces))


@dataclass
class FaceTable:
    """Global B-rep face numbering across the leaves of a CSG evaluation."""

    face_leaf: list      # face id -> index into leaves
    leaves: list         # Body leaves in numbering order
    face_material: list  # face id -> Material

    def add(self, leaf: Body, n_faces: int) -> int:
        start = len(self.face_leaf)
        self.leaves.append(leaf)
        self.face_leaf.extend([len(self.leaves) - 1] * n_faces)
        self.face_material.extend(leaf.face_materials.get(k, leaf.material) for k in range(n_faces))
        return start


def to_manifold(body: Body, tolerance: float, table: FaceTable):
    """Evaluate a CSG tree into a manifold3d.Manifold, numbering faces in ``table``."""
    import manifold3d as mf

    if body.op is None:
        if isinstance(body.shape, TriangleMesh):
            vertices, triangles, face = body.shape.vertices, body.shape.triangles, \
                body.shape.group
            check_watertight(vertices, triangles, body.name)
        else:
            vertices, triangles, face = tessellate(body.shape, tolerance, body.name)
        # an inside-out solid (negative signed volume) is turned right way out
        v = vertices[triangles]
        signed_volume = np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2])).sum() / 6
        if abs(signed_volume) <= 1e-12 * max(1.0, np.ptp(vertices, axis=0).max()) ** 3:
            raise SceneError(f"solid {body.name!r} has zero volume; give it a thickness")
        if signed_volume < 0:
            triangles = triangles[:, ::-1]
        start = table.add(body, len(body.shape.faces()))
        mesh = mf.Mesh64(vert_properties=np.ascontiguousarray(vertices, dtype=np.float64),
                         tri_verts=np.ascontiguousarray(triangles, dtype=np.uint64),
                         face_id=np.ascontiguousarray(face + start, dtype=np.uint64))
        manifold = mf.Manifold(mesh)
        if manifold.status() != mf.Error.NoError:
            raise SceneError(f"solid {body.name!r} is not a valid closed solid for the booleans "
                             f"(manifold3d: {manifold.status().name}); rebuild it from primitives")
        return manifold
    parts = [to_manifold(child, tolerance, table) for child in body.children]
    if body.op == "union":
        return mf.Manifold.batch_boolean(parts, mf.OpType.Add)
    if body.op == "intersection":
        return mf.Manifold.batch_boolean(parts, mf.OpType.Intersect)
    result = parts[0]
    if len(parts) > 1:
        result = result - mf.Manifold.batch_boolean(parts[1:], mf.OpType.Add)
    return result
