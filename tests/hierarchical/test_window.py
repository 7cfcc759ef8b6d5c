"""The window test of issue 26: a box 2 cm deep standing out of a wall, emitting, lights
the wall around it with no spikes. What the picture shows (Gouraud shading of the leaves'
radiosity) is measured along a line on the wall from the window's edge to the next wall,
at the window's mid-height: it falls, monotone within 1 % from one point to the next,
with links received at the leaves (``receive="leaves"``). With the default,
``receive="nodes"``, it does not: a leaf takes its ancestor's mean factor, and steps of
2.5 % show near the far corner (measured; see prosim.hierarchical's ``receive``).

Not measured here, and still there: the star-shaped spikes at the window's corners in
the Gouraud picture, where the mesher fans long triangles out of the window's outline
and the outline's vertices take the bright light beside the window (refinement shrinks
them toward min_area; the mid-height line does not cross them).
"""
import numpy as np
import pytest
from matplotlib.path import Path as Polygon

import prosim
from prosim.hierarchical import solve
from prosim.patches.smoothing import shaded_values

WINDOW = """
name = "window_room"
tolerance = 0.005

[materials.white]
reflectance = [0.7, 0.7, 0.7]

[materials.sky]
reflectance = 0.0
emission = [5, 5, 5]

[enclosure]
material = "white"
box = [4, 4, 2.5]
at = [0, 0, 1.25]

[[objects]]
name = "window"
material = "sky"
box = [1.0, 0.02, 0.8]
at = [0, 1.99, 1.3]
"""


def along_the_wall(solution, xs, height=1.3):
    """(k,) Gouraud-shaded luminance at (x, 2, height) on the wall y = 2 for x in xs."""
    e = solution.patches
    wall = np.flatnonzero(np.isclose(e.centroids[:, 1], 2.0) & (e.normals[:, 1] < -0.9))
    flat = e.polygons()[wall][:, :, [0, 2]]
    sides = np.where(e.corners[wall, 3] >= 0, 4, 3)
    which = []
    for x in xs:
        inside = [k for k, poly, n in zip(wall, flat, sides)
                  if Polygon(poly[:n]).contains_point((x, height), radius=1e-9)
                  or Polygon(poly[:n][::-1]).contains_point((x, height), radius=1e-9)]
        which.append(inside[0])
    points = np.column_stack([xs, np.full(len(xs), 2.0), np.full(len(xs), height)])
    shaded = shaded_values(e, solution.radiosity, np.array(which), points)
    return shaded @ np.array([0.2126, 0.7152, 0.0722])


@pytest.fixture(scope="module")
def window_patches(tmp_path_factory):
    path = tmp_path_factory.mktemp("window") / "window_room.toml"
    path.write_text(WINDOW)
    return prosim.make_patches(prosim.load_scene(path))


def test_the_wall_beside_a_thin_window_has_no_spikes(window_patches):
    """From the window's edge (x = 0.5) to 10 cm from the side wall: every step of 2 cm
    falls or rises by under 1 % (measured at quick settings: at most 0.13 % at eps 1e-3,
    near the far corner), and the light falls by more than half over the first 40 cm (to 19 %:
    the window does light it)."""
    result = solve(window_patches, eps=1e-3, receive="leaves")
    assert result.figures["leaves"] > window_patches.n           # refined near the window
    xs = np.linspace(0.52, 1.9, 70)
    light = along_the_wall(result.solution, xs)
    steps = light[1:] / light[:-1] - 1
    assert steps.max() < 1e-2, (xs[1 + np.argmax(steps)], steps.max())
    assert light[np.searchsorted(xs, 0.92)] < 0.5 * light[0]


def test_the_window_wall_agrees_with_exact_shadows_on_the_patches(window_patches):
    """The same line against nishita (exact form factors with shadows) solved directly on
    the patches: within 10 % of each other beyond 10 cm from the window, where the
    patches resolve the light (measured 6.1 % at quick settings)."""
    result = solve(window_patches, eps=1e-3, receive="leaves")
    reference = prosim.solve(window_patches, prosim.form_factors(window_patches, "nishita"),
                             "direct")
    xs = np.linspace(0.62, 1.9, 40)
    got, want = along_the_wall(result.solution, xs), along_the_wall(reference, xs)
    assert np.abs(got / want - 1).max() < 0.1
