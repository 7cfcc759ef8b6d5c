"""A solution out to the tools people view meshes with: PLY, glTF, VTK and OBJ files.

The mesh is the one Gouraud pictures draw: each patch's vertices split by smoothing group
(:func:`prosim.patches.smoothing.vertex_radiosity`), quads as two triangles where a format
wants triangles, each vertex's radiosity the area-weighted mean of its patches'. What goes
in each file (trimesh writes PLY, glTF and OBJ; pyvista the VTK file):

============  ===========================================================================
``.ply``      vertex colours (sRGB at the picture's exposure) and the raw vertex radiosity
              as the float properties ``radiosity_r``, ``radiosity_g``, ``radiosity_b``
``.glb``      glTF in one binary file: the same colours (``COLOR_0``) and the raw radiosity
              as the custom attribute ``_RADIOSITY`` (VEC3 float; glTF wants custom names
              to start with ``_``)
``.vtp``      the patches as they are (quads kept), for ParaView: cell data ``radiosity``,
              ``irradiance`` (where the solver gave it), ``patch``, ``material``, ``area``;
              point data ``vertex radiosity``; the material names in field data
``.obj``      vertex colours as the common ``v x y z r g b`` extension (linear 0..1 floats
              of the sRGB colours, as MeshLab and Blender read them); no texture
============  ===========================================================================

The exposure is that of the picture from the scene's camera
(:func:`prosim.render.exposure.view_exposure`, or the one given), so the colours are what
``prosim run``'s pictures show. Files are written under a temporary
name and renamed into place; an existing file is refused unless ``force``.

``solution.export(path)`` is this function too (as trimesh's ``mesh.export``): it is
attached to :class:`~prosim.records.Solution` here, so that the records, a lower layer, do
not import the writers.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import ProsimError
from .files import refuse_overwrite, replacing
from .geometry import split_quads
from .patches.smoothing import vertex_radiosity
from .render.exposure import view_exposure
from .records import Solution
from .render.tonemap import tone_map

FORMATS = (".ply", ".glb", ".vtp", ".obj")


def export(solution: Solution, path, exposure: float | None = None,
           force: bool = False) -> Path:
    """Write ``solution`` to ``path`` in the format its suffix names (see the module
    docstring); returns the path.

    Parameters
    ----------
    solution : Solution
        With its patches (every solver's and ``Solution.load``'s have them).
    path : str or Path
        Ending in one of :data:`FORMATS`.
    exposure : float, optional
        Radiosity that shows white is 1 / exposure; default the picture's.
    force : bool
        Overwrite an existing file.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise ProsimError(f"cannot export {path}: give a name ending in one of "
                          f"{', '.join(FORMATS)} (.glb for glTF)")
    if solution.patches is None:
        raise ProsimError(f"cannot export {path}: the solution has no patches to draw it on "
                          "(solve with prosim.solve, or load a solution.npz that has them)")
    refuse_overwrite(path, force, "an earlier export")
    patches = solution.patches
    if exposure is None:
        exposure = view_exposure(patches, solution.radiosity)
    points, corners, values = vertex_radiosity(patches, solution.radiosity)
    colours = tone_map(values, exposure)                                    # (m, 3) uint8
    with replacing(path) as part:
        if suffix == ".vtp":
            _vtp(solution, points, corners, values).save(str(part))
        else:
            part.write_bytes(_trimesh_bytes(suffix, points, corners, values, colours))
    return path


Solution.export = export


def _trimesh_bytes(suffix, points, corners, values, colours) -> bytes:
    import trimesh

    faces, _ = split_quads(corners)
    rgba = np.column_stack([colours, np.full(len(colours), 255, np.uint8)])
    mesh = trimesh.Trimesh(points, faces, vertex_colors=rgba, process=False)
    if suffix == ".ply":
        for k, band in enumerate("rgb"):
            mesh.vertex_attributes[f"radiosity_{band}"] = values[:, k].astype(np.float32)
        data = mesh.export(file_type="ply", include_attributes=True)
    elif suffix == ".obj":
        data = mesh.export(file_type="obj", include_color=True, include_normals=False)
    else:
        mesh.vertex_attributes["_RADIOSITY"] = values.astype(np.float32)
        data = mesh.export(file_type="glb")
    return data if isinstance(data, bytes) else data.encode()


def _vtp(solution: Solution, points, corners, values):
    import pyvista as pv        # an extra: loaded only when a .vtp is asked for

    patches = solution.patches
    sizes = np.where(corners[:, 3] >= 0, 4, 3)
    cells = np.column_stack([sizes, corners]).ravel()
    mesh = pv.PolyData(points, faces=cells[cells >= 0].astype(np.int64))
    mesh.cell_data["radiosity"] = solution.radiosity
    if solution.irradiance is not None:
        mesh.cell_data["irradiance"] = solution.irradiance
    mesh.cell_data["patch"] = np.arange(patches.n)
    mesh.cell_data["material"] = patches.material
    mesh.cell_data["area"] = patches.areas
    mesh.point_data["vertex radiosity"] = values
    mesh.field_data["material names"] = np.array([m.name for m in patches.materials])
    return mesh
