"""What a notebook shows that a PNG cannot: animations that play and 3-D views that turn.

Both come as ``IPython.display.HTML`` holding everything they need (the file's bytes as a
``data:`` URI; a view as pyvista's self-contained vtk.js page in an ``<iframe srcdoc>``),
so a notebook keeps them in its outputs and the course site (:mod:`prosim.site`) shows them
without a server and without fetching anything.
"""
from __future__ import annotations

import base64
import html
import tempfile
from pathlib import Path

import numpy as np

from ..errors import RenderError
from ..files import write_text
from ..records import Solution
from .views import linear_mesh, painting, pyvista


def inline(path):
    """An animation (GIF or MP4, as :func:`orbit`, :func:`fly` and :func:`convergence`
    write) to show in a notebook: nbconvert has no GIF or video output of its own, and a
    link to a temporary file would not last."""
    path = Path(path)
    kind = {".gif": "image/gif", ".mp4": "video/mp4"}.get(path.suffix.lower())
    if kind is None or not path.is_file():
        raise RenderError(f"{path}: give a GIF or MP4 file that exists (as orbit, fly and "
                          "convergence write)")
    from IPython.display import HTML

    uri = f"data:{kind};base64,{base64.b64encode(path.read_bytes()).decode()}"
    if kind == "image/gif":
        return HTML(f'<img src="{uri}" alt="{html.escape(path.name)}">')
    return HTML(f'<video src="{uri}" controls loop muted playsinline></video>')


def view_3d(solution: Solution, filename=None, exposure: float | None = None,
            size=(720, 480)):
    """A 3-D view of a solution to turn with the mouse: Gouraud colours (the vertex
    radiosities at the picture's exposure), drawn by vtk.js in the browser.

    Parameters
    ----------
    solution : Solution
        With its patches.
    filename : str or Path, optional
        Also write the view there as a standalone HTML page.
    exposure : float, optional
        As for :func:`prosim.render.render` (default: the exposure its picture from the
        scene's camera has, :func:`prosim.render.exposure.view_exposure`).
    size : (2,) int
        Width and height of the view in the notebook, in CSS pixels.

    Returns
    -------
    IPython.display.HTML
        An ``<iframe>`` holding the whole page.
    """
    if solution.patches is None:
        raise RenderError("this solution carries no patches to show; solve with "
                          "prosim.solve(patches, ...) or load a saved one with Solution.load")
    values, paint = painting(solution, "radiosity", exposure)
    points, faces, vertex_values = linear_mesh(solution.patches, values)
    pv = pyvista()
    mesh = pv.PolyData(points, faces=faces)
    mesh.point_data["shown"] = np.asarray(paint(vertex_values))
    plotter = pv.Plotter(off_screen=True)
    plotter.add_mesh(mesh, scalars="shown", rgb=True, lighting=False, culling="back")
    plotter.set_background("black")
    camera = solution.patches.camera
    if camera is not None:
        plotter.camera_position = [camera.eye, camera.target, camera.up]
        plotter.camera.view_angle = camera.fov
    try:
        with tempfile.TemporaryDirectory() as folder:
            plotter.trame.export_html(Path(folder) / "view.html")
            page = (Path(folder) / "view.html").read_text()
    except ImportError as exc:       # soft edge: 3-D views are an extra of pyvista's
        raise ImportError("3-D views need trame: pip install trame trame-vtk "
                          "trame-pyvista") from exc
    finally:
        plotter.close()
    if filename is not None:
        write_text(filename, page)
    from IPython.display import HTML

    width, height = size
    # in a <div>: IPython warns of a bare <iframe> (for a link, which this is not)
    return HTML(f'<div><iframe srcdoc="{html.escape(page)}" width="{width}" height="{height}" '
                'style="border: 0" title="3-D view: drag to turn, scroll to zoom"></iframe>'
                '<p>Drag to turn, scroll to zoom.</p></div>')
