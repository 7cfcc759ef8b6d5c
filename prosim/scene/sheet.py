"""Thin two-sided sheets: surfaces with no thickness, such as frosted glass or a paper screen.

A :class:`Sheet` is a build123d face or shell (not a solid) with a material. It takes no part
in the booleans: it stands in the air, and each of its facets becomes two patches, one per
side, each with its own radiosity. Light arriving at one side is reflected there (rho) and
transmitted out of the other side (tau) -- diffuse transmission (Rushmeier & Torrance 1987,
equation (4) of the original paper) without a wall thickness to model.
"""
from __future__ import annotations

from typing import Iterator

import numpy as np

from ..errors import SceneError
from ..materials import Material


class Sheet:
    """A material-tagged open surface of zero thickness, placed in the air.

    Parameters
    ----------
    shape : build123d Face, Shell, or Compound / list of faces
        Its faces' own orientation picks which side is the front; both sides are modelled.
    material : Material
        The same on both sides.
    name : str, optional
    """

    def __init__(self, shape, material: Material, name: str | None = None):
        if isinstance(shape, (list, tuple)):
            import build123d as bd
            shape = bd.Compound(children=list(shape)) if shape else None
        if shape is None or not hasattr(shape, "faces") or not hasattr(shape, "wrapped"):
            raise SceneError(f"Sheet {name!r}: {shape!r} is not a build123d face or shell; "
                             "build it with build123d, e.g. Face(Wire.make_polygon(...))")
        if not shape.faces():
            raise SceneError(f"Sheet {name!r} has no faces; give it a build123d Face or Shell")
        if shape.solids():
            raise SceneError(f"Sheet {name!r}: {type(shape).__name__} is a solid; a sheet is a "
                             "surface: pass its faces, or make it a Body")
        if not isinstance(material, Material):
            raise SceneError(f"Sheet {name!r}: material must be a prosim Material, got {material!r}")
        self.shape, self.material = shape, material
        self.name = name or "sheet"
        self.face_materials: dict[int, Material] = {}   # as a Body leaf has (FaceTable reads it)

    def moved(self, location) -> "Sheet":
        """The same sheet placed by a build123d Location."""
        return Sheet(location * self.shape, self.material, self.name)

    def leaves(self) -> Iterator["Sheet"]:
        yield self

    def __repr__(self) -> str:
        return f"Sheet({self.name!r}, material={self.material.name!r})"


def winding_numbers(points: np.ndarray, vertices: np.ndarray, triangles: np.ndarray,
                    block: int = 64) -> np.ndarray:
    """(p,) float: how many times the closed surface winds around each point (1 inside a
    surface oriented outward, 0 outside, 1/2 on it) -- the solid angle sum of Van Oosterom &
    Strackee (1983), robust where a ray test is not (points on faces, meshes with slivers).

    Parameters
    ----------
    points : (p, 3) float
    vertices : (v, 3) float
    triangles : (t, 3) int, counter-clockwise seen from outside
    """
    out = np.empty(len(points))
    corners = vertices[triangles]                                  # (t, 3, 3)
    for start in range(0, len(points), block):
        rel = corners[None] - points[start:start + block, None, None, :]   # (b, t, 3, 3)
        a, b, c = rel[..., 0, :], rel[..., 1, :], rel[..., 2, :]
        la, lb, lc = (np.linalg.norm(x, axis=-1) for x in (a, b, c))
        det = np.einsum("...i,...i", a, np.cross(b, c))
        den = (la * lb * lc + np.einsum("...i,...i", a, b) * lc
               + np.einsum("...i,...i", b, c) * la + np.einsum("...i,...i", c, a) * lb)
        out[start:start + block] = 2 * np.arctan2(det, den).sum(axis=1) / (4 * np.pi)
    return out
