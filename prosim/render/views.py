"""Solution -> pictures: the view-independent radiosities seen from any camera (pyvista).

The radiosities do not depend on the viewer (section II.3 of the original paper): a view is
only a projection of them, so one solution gives any number of views without solving again.
Nothing is lit at display time: each surface shows its own radiosity, tone-mapped.

Shadings
--------
``gouraud``
    Vertex radiosities (:mod:`prosim.patches.smoothing`) interpolated across each patch:
    linearly on triangles, bilinearly on quads (each quad drawn as a grid of
    ``subdivisions`` x ``subdivisions`` cells whose corners carry the bilinear values, since
    the graphics card would split it into two linear triangles).
``flat``
    One colour per patch: what the solver computed, unsmoothed.

``wireframe=True`` draws the patch edges over either.
"""
from __future__ import annotations

import os

import numpy as np

from ..errors import RenderError
from ..files import replacing
from ..photometry import LUMINANCE, weighted_percentile
from ..records import Camera, Patches, Solution
from ..scene.environment import default_camera
from .exposure import view_exposure
from .tonemap import tone_map
from ..patches.smoothing import vertex_radiosity

SHADINGS = ("gouraud", "flat")
MIN_PIXELS, MAX_PIXELS = 16, 8192        # the sides a picture may have
MAX_SUBDIVISIONS = 64


def pyvista():
    """The pyvista module, set to draw off screen (an ImportError with the install hint
    where it is missing)."""
    import warnings

    # pyvista loads pooch, whose tqdm.auto warns in a notebook without ipywidgets (every
    # lesson that draws showed it); PROSIM draws no progress bars there
    warnings.filterwarnings("ignore", message="IProgress not found")
    try:
        import pyvista as pv
    except ImportError as exc:  # soft edge: rendering is an extra
        raise ImportError("rendering needs pyvista: pip install pyvista") from exc
    if not os.environ.get("DISPLAY"):
        # off screen VTK warns "bad X server connection" at every window it opens: noise
        # where there is no display to connect to (its errors still show)
        from vtkmodules.vtkCommonCore import vtkLogger
        vtkLogger.SetStderrVerbosity(vtkLogger.VERBOSITY_ERROR)
    pv.OFF_SCREEN = True
    return pv


def render(solution: Solution, camera: Camera | None = None, filename=None,
           shading: str = "gouraud", wireframe: bool = False, exposure: float | None = None,
           size=(800, 600), subdivisions: int = 4, quantity="radiosity", label=None,
           clim=None) -> np.ndarray:
    """Render a solution's radiosities (or irradiances, in false colour) from a camera.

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
        Radiosity that shows as white is 1 / exposure; default: the exposure of
        :func:`prosim.render.exposure.view_exposure` (the area rule of
        :func:`prosim.photometry.auto_exposure`, lowered until at most 3 % of the lit
        pixels the camera sees would show white).
    size : (2,) int
        Width and height in pixels.
    subdivisions : int
        Cells per quad side for bilinear Gouraud shading.
    quantity : {"radiosity", "irradiance"} or (n,) float
        What to show: the radiosity, tone-mapped (what an eye would see), or the irradiance
        H = F B (the luminance of what arrives, per unit area) in false colour with a colour
        bar, in the units of the scene's emission (the bar ends at the 98th percentile by
        area; brighter patches show its top colour); or any per-patch values in false colour
        (an error map, say).
    label : str, optional
        The colour bar's title for false colour.
    clim : (2,) float, optional
        The colour bar's range (default 0 to the 98th percentile).

    Returns
    -------
    (height, width, 3) uint8
        The picture.
    """
    image = render_frames(solution, [camera], shading=shading, wireframe=wireframe,
                          exposure=exposure, size=size, subdivisions=subdivisions,
                          quantity=quantity, label=label, clim=clim)[0]
    if filename is not None:
        import imageio.v3 as iio
        with replacing(filename) as part:
            iio.imwrite(part, image)
    return image


def render_frames(solution: Solution, cameras, radiosities=None, shading: str = "gouraud",
                  wireframe: bool = False, exposure: float | None = None, size=(800, 600),
                  subdivisions: int = 4, quantity="radiosity", label=None, clim=None) -> list:
    """Pictures of one set of patches, drawn by one off-screen plotter (faster than a
    :func:`render` call each): a frame per camera, or per state of the radiosity.

    Parameters
    ----------
    solution : Solution
    cameras : sequence of Camera or None
        One per frame (None: the scene's camera); a single one is used for every frame.
    radiosities : sequence of (n, 3) float, optional
        A radiosity per frame (e.g. ``solution.states``; default: the solution's own), all
        shown at one exposure, that of the solution's own radiosity (by default the lowest
        any of the cameras asks for), so that light is seen to build up.
    shading, wireframe, exposure, size, subdivisions, quantity, label, clim
        As for :func:`render`.

    Returns
    -------
    list of (height, width, 3) uint8
    """
    check_picture(size, subdivisions)
    patches = solution.patches
    if patches is None:
        raise RenderError("this solution carries no patches to draw; solve with "
                          "prosim.solve(patches, ...) or load a saved one with Solution.load")
    if shading not in SHADINGS:
        raise RenderError(f"shading is {shading!r}; one of {', '.join(SHADINGS)}")
    cameras = list(cameras)
    for k, camera in enumerate(cameras):
        if camera is not None and not isinstance(camera, Camera):
            raise RenderError(f"camera {k} is {camera!r}, not a prosim Camera; make one with "
                              "prosim.Camera(eye=(x, y, z), target=(x, y, z))")
    cameras = [c or patches.camera or _default_camera(patches) for c in cameras]
    drawn_as_radiosity = isinstance(quantity, str) and quantity == "radiosity"
    if radiosities is not None and not drawn_as_radiosity:
        raise RenderError("radiosities per frame are drawn as radiosity; leave quantity alone")
    count = max(len(cameras), 1 if radiosities is None else len(radiosities))
    if len(cameras) not in (1, count) or (radiosities is not None
                                          and len(radiosities) not in (1, count)):
        raise RenderError(f"{len(cameras)} cameras and {len(radiosities)} radiosities: give "
                          "one of each per frame, or a single one to repeat")
    if exposure is None and drawn_as_radiosity:
        exposure = view_exposure(patches, solution.radiosity, cameras, size)
    values, paint = painting(solution, quantity, exposure)
    series = [values] if radiosities is None else [np.asarray(r, float) for r in radiosities]
    pv = pyvista()
    plotter = pv.Plotter(off_screen=True, window_size=list(size))
    meshes = []                                  # (mesh, field, how its values are made)
    if shading == "gouraud":
        points, cells, _ = _bilinear_mesh(patches, values, subdivisions)
        mesh = pv.PolyData(points, faces=cells)
        meshes.append((mesh, "point", lambda v: _bilinear_mesh(patches, v, subdivisions)[2]))
        # under it, the same surface shaded linearly and pushed back a little: where a quad's
        # grid meets a triangle's plain edge (a T-junction) rasterisation can leave a pixel
        # open, and this shows through there instead of the background
        base_points, base_cells, _ = linear_mesh(patches, values)
        base = pv.PolyData(base_points, faces=base_cells)
        meshes.append((base, "point", lambda v: linear_mesh(patches, v)[2]))
    else:
        mesh = patches.to_pyvista()
        meshes.append((mesh, "cell", lambda v: v))
    for k, (m, field, spread) in enumerate(meshes):
        getattr(m, f"{field}_data")["shown"] = paint(spread(series[0]))
        # each patch is seen from the side its normal points to only: the two sides of a
        # sheet lie in one plane, and without culling the far side would show in specks
        actor = plotter.add_mesh(m, scalars="shown", lighting=False, culling="back",
                                 **_colouring(quantity, values, k == 0, patches.areas, label,
                                              clim))
        if k == 1:
            actor.mapper.SetRelativeCoincidentTopologyPolygonOffsetParameters(4, 4)
    if wireframe:
        plotter.add_mesh(patches.to_pyvista().extract_all_edges(), color=(25, 25, 25),
                         line_width=0.6, lighting=False)
    plotter.set_background("black")
    images = []
    for frame in range(count):
        if frame and len(series) > 1:
            for m, field, spread in meshes:
                getattr(m, f"{field}_data")["shown"] = paint(spread(series[frame]))
        camera = cameras[frame if len(cameras) > 1 else 0]
        plotter.camera_position = [camera.eye, camera.target, camera.up]
        plotter.camera.view_angle = camera.fov
        plotter.render()
        images.append(plotter.screenshot(return_img=True))
    plotter.close()
    return images


QUANTITIES = ("radiosity", "irradiance")
IRRADIANCE_MAP = "inferno"
TOP_PERCENTILE = 98


def painting(solution: Solution, quantity, exposure):
    """The per-patch values to interpolate, (n, k), and how to turn them into what pyvista
    draws: display colours (radiosity) or one scalar for a colour map (the others)."""
    if not isinstance(quantity, str):
        values = np.asarray(quantity, dtype=float)
        if values.shape != (solution.patches.n,) or not np.all(np.isfinite(values)):
            raise RenderError(f"a quantity to draw must be {solution.patches.n} finite values, "
                              f"one per patch; got shape {values.shape}")
        return values[:, None], lambda v: v[:, 0]
    if quantity == "radiosity":
        exposure = view_exposure(solution.patches, solution.radiosity) if exposure is None \
            else exposure
        tone_map(np.zeros(3), exposure)          # a bad exposure is named before any drawing
        return solution.radiosity, lambda v: tone_map(v, exposure)
    if quantity == "irradiance":
        if solution.irradiance is None:
            raise RenderError("this solution has no irradiance (solutions saved before it was "
                              "kept); solve again to draw it")
        return (solution.irradiance @ LUMINANCE)[:, None], lambda v: v[:, 0]
    raise RenderError(f"quantity is {quantity!r}; one of {', '.join(QUANTITIES)}")


def _colouring(quantity, values: np.ndarray, bar: bool, areas=None, label=None,
               clim=None) -> dict:
    """pyvista's add_mesh options for a quantity: the colour bar of the irradiance ends at
    its TOP_PERCENTILE-th percentile by area (a few patches beside a lamp would otherwise
    leave the rest of the range unused); brighter patches show its top colour."""
    if isinstance(quantity, str) and quantity == "radiosity":
        return {"rgb": True}
    top = weighted_percentile(values[:, 0], areas, TOP_PERCENTILE)
    top = top if top > 0 else 1.0
    options = {"cmap": IRRADIANCE_MAP, "clim": list(clim or (0.0, top)), "show_scalar_bar": bar}
    if bar:
        title = label or "irradiance H = F B\n(emission units / area)"
        # white text with a black shadow: readable over light walls as over dark ones
        options["scalar_bar_args"] = {"title": title, "shadow": True,
                                      "color": "white", "fmt": "%.3g", "vertical": True,
                                      "position_x": 0.86, "position_y": 0.1, "width": 0.06,
                                      "height": 0.8}
    return options


def pixels(camera: Camera, size, points: np.ndarray) -> np.ndarray:
    """(p, 2) int (column, row) where ``points`` (p, 3) appear in a ``size`` picture from
    ``camera`` (a pinhole: the vertical field of view is ``camera.fov``, as pyvista's)."""
    forward, right, true_up = camera.frame()
    d = np.asarray(points, float) - np.asarray(camera.eye)
    depth = d @ forward
    half = np.tan(np.radians(camera.fov) / 2)
    width, height = size
    x = (d @ right) / (depth * half) * height / width
    y = (d @ true_up) / (depth * half)
    return np.stack([(1 + x) / 2 * width, (1 - y) / 2 * height], axis=1).astype(int)


def _default_camera(patches: Patches) -> Camera:
    return default_camera(patches.vertices)


def linear_mesh(patches: Patches, values: np.ndarray):
    """The patches with vertex values (the card interpolates linearly): points (m, 3),
    pyvista cells, values (m, k)."""
    points, corners, vertex_values = vertex_radiosity(patches, values)
    sizes = np.where(patches.is_quad, 4, 3)
    faces = np.column_stack([sizes, corners]).ravel()
    return points, faces[faces >= 0].astype(np.int64), vertex_values


def check_picture(size, subdivisions: int = 1) -> None:
    """A RenderError unless ``size`` is two whole numbers of pixels from MIN_PIXELS to
    MAX_PIXELS (VTK aborts the whole process on a window it cannot make; a zero size it
    silently makes 300 x 300) and ``subdivisions`` from 1 to MAX_SUBDIVISIONS."""
    try:
        width, height = size
    except (TypeError, ValueError):
        raise RenderError(f"size is {size!r}; give (width, height) in pixels, e.g. (800, 600)") \
            from None
    for name, value in (("width", width), ("height", height)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or \
                not MIN_PIXELS <= value <= MAX_PIXELS:
            raise RenderError(f"picture {name} is {value!r}; give a whole number of pixels from "
                              f"{MIN_PIXELS} to {MAX_PIXELS}")
    if isinstance(subdivisions, bool) or not isinstance(subdivisions, (int, np.integer)) or \
            not 1 <= subdivisions <= MAX_SUBDIVISIONS:
        raise RenderError(f"subdivisions is {subdivisions!r}; give a whole number from 1 to "
                          f"{MAX_SUBDIVISIONS} (cells along a quad's side; a quad of a good "
                          "mesh shows no more than 16)")


def _bilinear_mesh(patches: Patches, values: np.ndarray, k: int):
    """Triangles as they are, quads as k x k grids; vertex values (n, c) carried along.

    Returns points (m, 3), pyvista cells (flat int array), values (m, c)."""
    points, corners, values = vertex_radiosity(patches, values)
    tri = corners[~patches.is_quad][:, :3]
    quads = corners[patches.is_quad]                              # (q, 4)
    s = np.linspace(0, 1, k + 1)
    u, v = np.meshgrid(s, s, indexing="ij")                       # (k + 1, k + 1)
    w = np.stack([(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v], axis=-1).reshape(-1, 4)
    grid_points = np.einsum("gc,qcx->qgx", w, points[quads]).reshape(-1, 3)
    grid_values = np.einsum("gc,qcx->qgx", w, values[quads]).reshape(-1, values.shape[1])
    index = np.arange((k + 1) ** 2).reshape(k + 1, k + 1)
    cell = np.stack([index[:-1, :-1], index[1:, :-1], index[1:, 1:], index[:-1, 1:]],
                    axis=-1).reshape(-1, 4)                        # (k * k, 4)
    offset = len(points) + (k + 1) ** 2 * np.arange(len(quads))
    quad_cells = (cell[None] + offset[:, None, None]).reshape(-1, 4)
    faces = np.concatenate([np.column_stack([np.full(len(tri), 3), tri]).ravel(),
                            np.column_stack([np.full(len(quad_cells), 4), quad_cells]).ravel()])
    return (np.concatenate([points, grid_points]), faces.astype(np.int64),
            np.concatenate([values, grid_values]))
