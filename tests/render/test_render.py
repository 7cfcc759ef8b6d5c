"""Pictures of solutions: content, not just files. Off screen and deterministic."""
import numpy as np
import pytest

import prosim
from prosim import Camera, Solution
from prosim.render import pixels, vertex_radiosity
from prosim.photometry import LUMINANCE

SIZE = (320, 240)


def solved(name, max_edge=None, **params):
    patches = prosim.make_patches(prosim.load_scene(name, **params), max_edge=max_edge)
    return prosim.solve(patches, prosim.form_factors(patches, "hemicube", resolution=32), "direct")


@pytest.fixture(scope="module")
def cornell():
    return solved("cornell_box", max_edge=0.07)


def _at(image, camera, points):
    """(p, 3) float colours of the pixels where ``points`` appear."""
    col, row = pixels(camera, SIZE, points).T
    assert np.all((0 <= col) & (col < SIZE[0]) & (0 <= row) & (row < SIZE[1]))
    return image[row, col].astype(float)


def test_vertex_radiosities_keep_each_region_to_itself():
    # a uniform B per region gives exactly that B at every vertex of it, however the
    # regions around differ: creases and material edges stay sharp
    patches = prosim.make_patches(prosim.load_scene("cornell_box"), max_edge=0.15)
    values = patches.region[:, None] * np.array([1.0, 2.0, 3.0])
    points, corners, vertex_values = vertex_radiosity(patches, values)
    for i in range(patches.n):
        c = corners[i][corners[i] >= 0]
        assert np.allclose(vertex_values[c], values[i], rtol=1e-12, atol=0)
        assert np.allclose(points[c], patches.vertices[patches.corners[i][patches.corners[i] >= 0]])
    # one point per (vertex, region): a vertex on a crease between two walls is two points
    assert len(points) == len({(v, r) for r, row in zip(patches.region, patches.corners)
                               for v in row if v >= 0})


def test_renders_are_deterministic_and_the_furnace_is_uniform():
    solution = solved("furnace", max_edge=0.25)
    first = prosim.render(solution, size=SIZE)
    again = prosim.render(solution, size=SIZE)
    assert first.shape == (SIZE[1], SIZE[0], 3) and np.array_equal(first, again)
    # B = E / (1 - rho) everywhere (to the hemicube's accuracy): one colour in every pixel
    assert first.min() > 100 and int(first.max()) - int(first.min()) <= 2
    flat = prosim.render(solution, size=SIZE, shading="flat")
    assert int(flat.max()) - int(flat.min()) <= 2


def test_colour_bleeds_onto_the_back_wall_of_the_cornell_box(cornell):
    patches, camera = cornell.patches, cornell.patches.camera
    image = prosim.render(cornell, size=SIZE)
    white = patches.material == [m.name for m in patches.materials].index("white")
    back = white & (patches.normals[:, 1] < -0.99) & (patches.centroids[:, 2] > 0.42)
    x = patches.centroids[:, 0]
    near_red, near_green = back & (x < 0.1), back & (x > 0.556 - 0.1)
    assert near_red.sum() >= 2 and near_green.sum() >= 2
    red_side = _at(image, camera, patches.centroids[near_red]).mean(axis=0)
    green_side = _at(image, camera, patches.centroids[near_green]).mean(axis=0)
    # redder (R against G) beside the red wall, greener beside the green one: on screen,
    # as in the radiosities themselves
    assert red_side[0] / red_side[1] > 1.05 * green_side[0] / green_side[1]
    B = cornell.radiosity
    assert B[near_red, 0].mean() / B[near_red, 1].mean() > \
        1.05 * B[near_green, 0].mean() / B[near_green, 1].mean()


def test_the_lit_face_of_the_inner_cube_is_brighter_than_its_shadowed_side():
    solution = solved("cube_in_cube", max_edge=0.25)
    patches = solution.patches
    cube = patches.material == [m.name for m in patches.materials].index("blue")
    front = cube & (patches.normals[:, 1] < -0.99)          # sees the lamp at an angle
    bottom = cube & (patches.normals[:, 2] < -0.99)         # faces the floor: in shadow
    below = Camera(eye=(0.35, -0.9, 0.25), target=(0, 0, 1.0), fov=60)   # sees both faces
    image = prosim.render(solution, below, size=SIZE)
    lit = _at(image, below, patches.centroids[front]) @ LUMINANCE
    dark = _at(image, below, patches.centroids[bottom]) @ LUMINANCE
    assert lit.min() > dark.max()


def test_a_saved_solution_gives_new_views_without_solving(cornell, tmp_path, monkeypatch):
    cornell.save(tmp_path / "cornell.npz")

    def no_solving(*args, **kwargs):
        raise AssertionError("rendering solved again")
    monkeypatch.setattr(prosim.solvers, "solve", no_solving)
    monkeypatch.setattr(prosim, "solve", no_solving)
    loaded = Solution.load(tmp_path / "cornell.npz")
    assert loaded.patches.camera == cornell.patches.camera
    one = prosim.render(loaded, size=SIZE)
    other = prosim.render(loaded, Camera(eye=(0.1, 0.1, 0.45), target=(0.4, 0.5, 0.1), fov=70),
                          size=SIZE)
    assert np.array_equal(one, prosim.render(cornell, size=SIZE))   # the same view as before
    assert np.abs(one.astype(int) - other).mean() > 5                # a different one


def test_wireframe_draws_the_patch_edges_and_bad_options_are_named(cornell):
    plain = prosim.render(cornell, size=SIZE, shading="flat")
    wired = prosim.render(cornell, size=SIZE, shading="flat", wireframe=True)
    assert (wired.sum(axis=2) < plain.sum(axis=2) - 60).mean() > 0.02   # dark lines
    with pytest.raises(ValueError, match="shading"):
        prosim.render(cornell, shading="phong")
    with pytest.raises(ValueError, match="exposure"):
        prosim.render(cornell, exposure=-1)
    with pytest.raises(ValueError, match="no patches"):
        prosim.render(Solution(cornell.radiosity, cornell.areas, "direct"))


def test_irradiance_in_false_colour(cornell, tmp_path):
    # the solver keeps H = F B; saved and loaded with the solution
    patches = cornell.patches
    F = prosim.form_factors(patches, "hemicube", resolution=32)
    assert np.allclose(cornell.irradiance, F.matrix @ cornell.radiosity, rtol=1e-12)
    cornell.save(tmp_path / "c.npz")
    loaded = Solution.load(tmp_path / "c.npz")
    assert np.array_equal(loaded.irradiance, cornell.irradiance)
    image = prosim.render(loaded, size=SIZE, quantity="irradiance")
    assert image.shape == (SIZE[1], SIZE[0], 3) and not np.array_equal(
        image, prosim.render(loaded, size=SIZE))
    # a furnace receives B everywhere (rows sum to 1): one colour but for the colour bar
    furnace = solved("furnace", max_edge=0.25)
    assert np.allclose(furnace.irradiance, furnace.radiosity, rtol=1e-6)
    with pytest.raises(ValueError, match="quantity"):
        prosim.render(furnace, quantity="luminance")
    with pytest.raises(ValueError, match="no irradiance"):
        prosim.render(Solution(furnace.radiosity, furnace.areas, "direct",
                               patches=furnace.patches), quantity="irradiance")


def test_animations_orbit_the_view_and_show_light_spreading(cornell, tmp_path):
    import imageio.v3 as iio

    from prosim.render import convergence, orbit
    path = orbit(cornell, tmp_path / "orbit.gif", frames=6, degrees=40, size=(96, 64))
    frames = iio.imread(path, index=None)
    assert frames.shape[:3] == (6, 64, 96)
    assert np.abs(frames[0].astype(int) - frames[-1]).mean() > 5      # the camera moved
    patches = cornell.patches
    F = prosim.form_factors(patches, "hemicube", resolution=32)
    raw = prosim.solve(patches, F, "progressive", tol=1e-3, max_steps=10_000,
                       shots_per_step=10, keep_states=True, ambient=False)
    frames = iio.imread(convergence(raw, tmp_path / "light.gif", frames=8, size=(96, 64)),
                        index=None)
    brightness = frames.reshape(len(frames), -1).mean(axis=1)
    assert len(frames) == 8 and brightness[0] < 0.5 * brightness[-1]
    assert np.all(np.diff(brightness) > -1.0)         # light only accumulates
    # with the ambient term (the default) even the first picture is about as bright as the last
    shooting = prosim.solve(patches, F, "progressive", tol=1e-3, max_steps=10_000,
                            shots_per_step=10, keep_states=True)
    assert np.allclose(shooting.radiosity, raw.radiosity)       # only the pictures differ
    frames = iio.imread(convergence(shooting, tmp_path / "light.gif", frames=8, size=(96, 64)),
                        index=None)
    brightness = frames.reshape(len(frames), -1).mean(axis=1)
    assert abs(brightness[0] - brightness[-1]) < 0.1 * brightness[-1]
    movie = convergence(shooting, tmp_path / "light.mp4", frames=4, size=(96, 64))
    assert movie.stat().st_size > 0
    with pytest.raises(ValueError, match="keep_states"):
        convergence(cornell, tmp_path / "none.gif")
    with pytest.raises(ValueError, match="gif or .mp4"):
        orbit(cornell, tmp_path / "orbit.avi", frames=2)


def test_comparison_panel_measures_each_solution_against_the_reference(cornell, tmp_path):
    import imageio.v3 as iio

    from prosim.render import comparison, convergence_plot
    patches = cornell.patches
    coarse = prosim.solve(patches, prosim.form_factors(patches, "hemicube", resolution=8), "direct")
    summary = comparison({"hemicube 8": coarse, "itself": cornell}, cornell, tmp_path / "p.png",
                         size=(96, 64))
    assert summary["itself"] == (0.0, 0.0)
    assert summary["hemicube 8"][0] > summary["hemicube 8"][1] > 1e-4   # coarser: an error
    panel = iio.imread(tmp_path / "p.png")
    assert panel.shape[0] > 2 * 64 and panel.shape[1] >= 2 * 96
    with pytest.raises(ValueError, match="same patches"):
        comparison({"other": solved("furnace", max_edge=0.5)}, cornell, tmp_path / "q.png")
    F = prosim.form_factors(patches, "hemicube", resolution=32)
    convergence_plot({n: prosim.solve(patches, F, n) for n in ("jacobi", "gauss_seidel")},
                     tmp_path / "c.png")
    assert iio.imread(tmp_path / "c.png").shape[2] in (3, 4)
    # a per-patch error map can be drawn on its own, with a bad one named
    with pytest.raises(ValueError, match="one per patch"):
        prosim.render(cornell, quantity=np.zeros(3))


def test_a_fly_through_passes_its_waypoints_and_error_falls_with_time(cornell, tmp_path):
    import imageio.v3 as iio

    from prosim.render import error_plot, fly, path_cameras
    a = Camera(eye=(0.1, 0.05, 0.3), target=(0.3, 0.5, 0.3), fov=60)
    b = Camera(eye=(0.45, 0.05, 0.3), target=(0.3, 0.5, 0.2), fov=50)
    c = Camera(eye=(0.45, 0.3, 0.45), target=(0.1, 0.5, 0.1), fov=70)
    cameras = path_cameras([a, b, c], frames=5)
    assert cameras[0] == a and cameras[-1] == c          # it starts and ends at the waypoints
    # the eye moves at a constant speed along the legs: the middle frame is half way
    eyes = np.array([a.eye, b.eye, c.eye])
    legs = np.linalg.norm(np.diff(eyes, axis=0), axis=1)
    half = legs.sum() / 2
    first = half <= legs[0]
    expected = eyes[0] + (eyes[1] - eyes[0]) * half / legs[0] if first else \
        eyes[1] + (eyes[2] - eyes[1]) * (half - legs[0]) / legs[1]
    assert np.allclose(path_cameras([a, b, c], frames=3)[1].eye, expected)
    frames = iio.imread(fly(cornell, tmp_path / "fly.gif", [a, b, c], frames=5, size=(64, 48)),
                        index=None)
    assert len(frames) == 5
    patches = cornell.patches
    F = prosim.form_factors(patches, "hemicube", resolution=32)
    runs = {n: prosim.solve(patches, F, n, tol=1e-6, keep_states=True) for n in ("jacobi", "cg")}
    curves = error_plot(runs, cornell, tmp_path / "error.png")
    for seconds, errors in curves.values():
        assert errors[-1] < 1e-4 < errors[0] and np.all(np.diff(seconds) >= 0)


def test_the_facets_of_a_curved_surface_shade_as_one_surface():
    from prosim.patches.smoothing import smoothing_groups
    patches = prosim.make_patches(prosim.load_scene("ball_on_pedestal"))
    ball = patches.material == [m.name for m in patches.materials].index("ball")
    groups = smoothing_groups(patches)
    faces = patches.source_face
    # every patch of one B-rep face is in one group, even where the facets are many regions
    for face in np.unique(faces[ball]):
        assert len(np.unique(groups[faces == face])) == 1
    assert len(np.unique(patches.region[ball])) > len(np.unique(groups[ball]))
    # walls still keep to themselves: a room's six walls are six groups
    room = prosim.make_patches(prosim.load_scene("furnace"), max_edge=0.5)
    assert len(np.unique(smoothing_groups(room))) == 6
