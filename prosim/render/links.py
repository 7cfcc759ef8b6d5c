"""The links of one patch in a hierarchical solution, drawn: what hierarchical radiosity
keeps instead of the matrix's row (Hanrahan, Salzman & Aupperle 1991).

Each link that ends in the patch (at the patch, one of its elements, or a cluster that
holds it) is a line from where it ends in the patch to the middle of its source (a node
of a quadtree, or a cluster's box), coloured by the light it carries (A_r F_rs V_rs B_s;
for a cluster link, the patch's share of its rank-one sum), on a log scale; the scene is
drawn dimmed under it.
"""
from __future__ import annotations

import numpy as np

from ..errors import RenderError
from ..files import replacing
from ..geometry import polygon_geometry
from ..hierarchical import HierarchicalSolution
from ..hierarchical.cluster_links import Ends, operators
from ..photometry import auto_exposure
from ..records import Camera
from ..scene.environment import default_camera
from .tonemap import tone_map
from .views import check_picture, pyvista

LINK_MAP = "plasma"
DIM = 0.35          # the scene's tone-mapped colours, times this


def link_lines(result: HierarchicalSolution, patch: int):
    """The links that end in ``patch``: (k, 2, 3) float line ends (receiver, source) and
    (k,) float the light each brings the patch (max band; of a cluster link, the patch's
    share), node links first, then cluster links (a cluster that holds the patch receives
    at the patch's centroid). Their sum is the power the patch gathers."""
    h = result.hierarchy
    if not isinstance(patch, (int, np.integer)) or not 0 <= patch < h.patches.n:
        raise RenderError(f"patch is {patch!r}; give a patch index from 0 to "
                          f"{h.patches.n - 1}")
    centroid = polygon_geometry(h.vertices, h.corners)[2]
    b = result.node_radiosity.max(axis=1)
    links = result.links
    mine = h.patch[links.receiver] == patch
    r, s = links.receiver[mine], links.source[mine]
    lines = [np.stack([centroid[r], centroid[s]], axis=1)]
    light = [h.areas()[r] * links.transfer[mine] * b[s]]
    cl, clusters = result.cluster_links, result.clusters
    if clusters is not None and cl is not None and len(cl):
        ends = Ends.of(clusters, h)
        holds = np.zeros(len(cl), bool)
        node = cl.receiver >= 0
        holds[node] = h.patch[cl.receiver[node]] == patch
        where = np.flatnonzero(clusters.order == patch)[0]
        cluster = ~cl.receiver[~node]
        holds[~node] = (clusters.lo[cluster] <= where) & (where < clusters.hi[cluster])
        chosen = cl.select(holds)
        emit, gather = operators(chosen, ends)
        inside = np.flatnonzero(h.patch == patch)          # the patch's own share of each
        share = gather[inside].T @ ends.area[inside]
        light.append(share * (emit @ result.node_radiosity).max(axis=1))
        start = np.where((chosen.receiver >= 0)[:, None],
                         centroid[np.maximum(chosen.receiver, 0)], h.patches.centroids[patch])
        lines.append(np.stack([start, ends.centers(chosen.source)], axis=1))
    return np.concatenate(lines), np.concatenate(light)


def draw_links(result: HierarchicalSolution, patch: int, camera: Camera | None = None,
               filename=None, size=(800, 600)) -> np.ndarray:
    """A picture of the links of ``patch`` (see the module docstring).

    Parameters
    ----------
    result : HierarchicalSolution
        From :func:`prosim.hierarchical.solve`.
    patch : int
        An input patch.
    camera : Camera, optional
        Default: the scene's.
    filename : str or Path, optional
        Also write the picture there (PNG).
    size : (2,) int

    Returns
    -------
    (height, width, 3) uint8
    """
    if not isinstance(result, HierarchicalSolution):
        raise RenderError(f"draw_links needs what prosim.hierarchical.solve returns, got "
                          f"{type(result).__name__}")
    check_picture(size)
    lines, light = link_lines(result, patch)
    if not len(lines):
        raise RenderError(f"patch {patch} has no links (it sees nothing)")
    solution = result.solution
    leaves = solution.patches
    camera = camera or leaves.camera or default_camera(leaves.vertices)
    pv = pyvista()
    plotter = pv.Plotter(off_screen=True, window_size=list(size))
    mesh = leaves.to_pyvista()
    shown = tone_map(solution.radiosity, auto_exposure(leaves, solution.radiosity))
    mesh.cell_data["shown"] = (DIM * shown.astype(float)).astype(np.uint8)
    plotter.add_mesh(mesh, scalars="shown", rgb=True, lighting=False, culling="back")
    segments = pv.PolyData(lines.reshape(-1, 3),
                           lines=np.column_stack([np.full(len(lines), 2),
                                                  2 * np.arange(len(lines)),
                                                  2 * np.arange(len(lines)) + 1]).ravel())
    shown = np.log10(np.maximum(light, light.max() * 1e-6))
    segments.cell_data["log10 light"] = shown
    plotter.add_mesh(segments, scalars="log10 light", cmap=LINK_MAP, line_width=1.5,
                     lighting=False, scalar_bar_args={"title": "log10 light carried"})
    plotter.set_background("black")
    plotter.camera_position = [camera.eye, camera.target, camera.up]
    plotter.camera.view_angle = camera.fov
    plotter.render()
    image = plotter.screenshot(return_img=True)
    plotter.close()
    if filename is not None:
        import imageio.v3 as iio
        with replacing(filename) as part:
            iio.imwrite(part, image)
    return image
