"""Solution -> pictures: the view-independent radiosities seen from any camera (pyvista).

The radiosities do not depend on the viewer (section II.3 of the original paper): a view is
only a projection of them, so one solution gives any number of views without solving again.
Nothing is lit at display time: each surface shows its own radiosity, tone-mapped.

Shadings
--------
``gouraud``
    Vertex radiosities (:mod:`prosim.render.vertices`) interpolated across each patch:
    linearly on triangles, bilinearly on quads (each quad drawn as a grid of
    ``subdivisions`` x ``subdivisions`` cells whose corners carry the bilinear values, since
    the graphics card would split it into two linear triangles).
``flat``
    One colour per patch: what the solver computed, unsmoothed.

``wireframe=True`` draws the patch edges over either.
"""
from __future__ import annotations

import numpy as np

from ..records import Camera, Patches, Solution
from .tonemap import auto_exposure, tone_map
from .vertices import vertex_radiosity

SHADINGS = ("gouraud", "flat")


def _pyvista():
    try:
        import pyvista as pv
    except ImportError as exc:  # soft edge: rendering is an extra
        raise ImportError("rendering needs pyvista: pip install pyvista") from exc
    pv.OFF_SCREEN = True
    return pv


def render(solution: Solution, camera: Camera | None = None, filename=None,
           shading: str = "gouraud", wireframe: bool = False, exposure: float | None = None,
           size=(800, 600), subdivisions: int = 4) -> np.ndarray:
    """Render a solution's radiosities from a camera, off screen.

    Parameters
    ----------
    solution : Solution
        With its patches (as ``prosim.solve`` and ``Solution.load`` give it).
    camera : Camera, optional
        Default: the scene's camera, kept with the patches.
    filename : str or Path, optional
        Also write the picture there (PNG).
    shading : {"gouraud", "flat"}
    wireframe : bool
        Draw the patch edges.
    exposure : float, optional
        Radiosity that shows as white is 1 / exposure; default :func:`auto_exposure`.
    size : (2,) int
        Width and height in pixels.
    subdivisions : int
        Cells per quad side for bilinear Gouraud shading.

    Returns
    -------
    (height, width, 3) uint8
        The picture.
    """
    patches = solution.patches
    if patches is None:
        raise ValueError("this solution carries no patches to draw; solve with "
                         "prosim.solve(patches, ...) or load a saved one with Solution.load")
    if shading not in SHADINGS:
        raise ValueError(f"shading is {shading!r}; one of {', '.join(SHADINGS)}")
    camera = camera or patches.camera or _default_camera(patches)
    exposure = auto_exposure(patches, solution.radiosity) if exposure is None else exposure
    pv = _pyvista()
    plotter = pv.Plotter(off_screen=True, window_size=list(size))
    if shading == "gouraud":
        points, cells, colours = _bilinear_mesh(patches, solution.radiosity, subdivisions)
        mesh = pv.PolyData(points, faces=cells)
        mesh.point_data["colour"] = tone_map(colours, exposure)
        # under it, the same surface shaded linearly and pushed back a little: where a quad's
        # grid meets a triangle's plain edge (a T-junction) rasterisation can leave a pixel
        # open, and this shows through there instead of the background
        base = _linear_mesh(pv, patches, solution.radiosity, exposure)
        actor = plotter.add_mesh(base, scalars="colour", rgb=True, lighting=False, culling="back")
        actor.mapper.SetRelativeCoincidentTopologyPolygonOffsetParameters(4, 4)
    else:
        mesh = patches.to_pyvista()
        mesh.cell_data["colour"] = tone_map(solution.radiosity, exposure)
    # each patch is seen from the side its normal points to only: the two sides of a sheet lie
    # in one plane, and without culling the far side would show through in specks
    plotter.add_mesh(mesh, scalars="colour", rgb=True, lighting=False, show_edges=False,
                     culling="back")
    if wireframe:
        plotter.add_mesh(patches.to_pyvista().extract_all_edges(), color=(25, 25, 25),
                         line_width=0.6, lighting=False)
    plotter.set_background("black")
    plotter.camera_position = [camera.eye, camera.target, camera.up]
    plotter.camera.view_angle = camera.fov
    image = plotter.screenshot(None if filename is None else str(filename), return_img=True)
    plotter.close()
    return image


def pixels(camera: Camera, size, points: np.ndarray) -> np.ndarray:
    """(p, 2) int (column, row) where ``points`` (p, 3) appear in a ``size`` picture from
    ``camera`` (a pinhole: the vertical field of view is ``camera.fov``, as pyvista's)."""
    eye, target, up = (np.asarray(v, float) for v in (camera.eye, camera.target, camera.up))
    forward = (target - eye) / np.linalg.norm(target - eye)
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    true_up = np.cross(right, forward)
    d = np.asarray(points, float) - eye
    depth = d @ forward
    half = np.tan(np.radians(camera.fov) / 2)
    width, height = size
    x = (d @ right) / (depth * half) * height / width
    y = (d @ true_up) / (depth * half)
    return np.stack([(1 + x) / 2 * width, (1 - y) / 2 * height], axis=1).astype(int)


def _default_camera(patches: Patches) -> Camera:
    from ..scene.environment import default_camera
    return default_camera(patches.vertices)


def _linear_mesh(pv, patches: Patches, radiosity: np.ndarray, exposure: float):
    """The patches with tone-mapped vertex radiosities (the card interpolates linearly)."""
    points, corners, values = vertex_radiosity(patches, radiosity)
    sizes = np.where(patches.is_quad, 4, 3)
    faces = np.column_stack([sizes, corners]).ravel()
    mesh = pv.PolyData(points, faces=faces[faces >= 0].astype(np.int64))
    mesh.point_data["colour"] = tone_map(values, exposure)
    return mesh


def _bilinear_mesh(patches: Patches, radiosity: np.ndarray, k: int):
    """Triangles as they are, quads as k x k grids; vertex radiosities carried along.

    Returns points (m, 3), pyvista cells (flat int array), values (m, 3)."""
    if not (isinstance(k, (int, np.integer)) and k >= 1):
        raise ValueError(f"subdivisions is {k!r}; give a positive integer")
    points, corners, values = vertex_radiosity(patches, radiosity)
    tri = corners[~patches.is_quad][:, :3]
    quads = corners[patches.is_quad]                              # (q, 4)
    s = np.linspace(0, 1, k + 1)
    u, v = np.meshgrid(s, s, indexing="ij")                       # (k + 1, k + 1)
    w = np.stack([(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v], axis=-1).reshape(-1, 4)
    grid_points = np.einsum("gc,qcx->qgx", w, points[quads]).reshape(-1, 3)
    grid_values = np.einsum("gc,qcx->qgx", w, values[quads]).reshape(-1, 3)
    index = np.arange((k + 1) ** 2).reshape(k + 1, k + 1)
    cell = np.stack([index[:-1, :-1], index[1:, :-1], index[1:, 1:], index[:-1, 1:]],
                    axis=-1).reshape(-1, 4)                        # (k * k, 4)
    offset = len(points) + (k + 1) ** 2 * np.arange(len(quads))
    quad_cells = (cell[None] + offset[:, None, None]).reshape(-1, 4)
    faces = np.concatenate([np.column_stack([np.full(len(tri), 3), tri]).ravel(),
                            np.column_stack([np.full(len(quad_cells), 4), quad_cells]).ravel()])
    return (np.concatenate([points, grid_points]), faces.astype(np.int64),
            np.concatenate([values, grid_values]))
