"""The quick pre-visualisation: where things are, flat-shaded by material colour, off screen."""
from __future__ import annotations

import numpy as np

from ..errors import RenderError
from ..files import replacing
from ..records import Camera, Patches
from .views import check_picture, pyvista


def material_colours(patches: Patches) -> np.ndarray:
    """(n, 3) float in [0, 1]: reflectance as colour, emitters shown white-hot."""
    colour = np.clip(patches.reflectance / max(patches.reflectance.max(), 1e-9), 0, 1) * 0.9
    emitting = patches.emission.max(axis=1) > 0
    colour[emitting] = np.clip(0.6 + 0.4 * patches.emission[emitting] /
                               patches.emission[emitting].max(), 0, 1)
    return colour


def preview(patches: Patches, camera: Camera, filename, size=(800, 600), edges: bool = True):
    """Render the patches flat-shaded with headlight lighting and save a PNG.

    Parameters
    ----------
    patches : Patches
    camera : Camera
    filename : str or Path
    size : (2,) int, pixels
    edges : bool, draw the patch edges
    """
    check_picture(size)
    if not isinstance(camera, Camera):
        raise RenderError(f"preview's camera is {camera!r}, not a prosim Camera")
    pv = pyvista()
    mesh = patches.to_pyvista()
    mesh.cell_data["colour"] = (material_colours(patches) * 255).astype(np.uint8)
    plotter = pv.Plotter(off_screen=True, window_size=list(size))
    plotter.add_mesh(mesh, scalars="colour", rgb=True, show_edges=edges, edge_color=(40, 40, 40),
                     line_width=0.5, lighting=True, smooth_shading=False, ambient=0.45, diffuse=0.6)
    plotter.camera_position = [camera.eye, camera.target, camera.up]
    plotter.camera.view_angle = camera.fov
    plotter.set_background("black")
    # a light at the eye: the preview shows shape, not radiosity
    plotter.remove_all_lights()
    plotter.add_light(pv.Light(position=camera.eye, focal_point=camera.target, light_type="headlight"))
    with replacing(filename) as part:
        plotter.screenshot(str(part))
    plotter.close()
    return filename
