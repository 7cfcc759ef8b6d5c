"""Every registered method: the contract, physics, declared accuracy and convergence."""
import numpy as np
import pytest

from prosim import FormFactors, Patches, load_scene, make_patches
from prosim.formfactors import METHODS, form_factors, get_method
from prosim.formfactors import closed_forms as cf
from prosim.formfactors.base import FormFactorError
from prosim.formfactors.polygons import point_to_polygon
from prosim.formfactors.raycast import ESTIMATORS
from tests.formfactors.cases import GREY, facing_rectangles, unit_cube


def registered() -> list[str]:
    """The registered methods' names: what every contract test here runs over."""
    return sorted(METHODS)


def declared(name):
    """The accuracy method ``name`` declares (its class's ``declared``)."""
    assert METHODS[name].declared is not None, f"{name} declares no accuracy"
    return METHODS[name].declared


@pytest.fixture(scope="module")
def cube():
    return unit_cube(2)


@pytest.fixture(scope="module")
def cube_reference(cube):
    return form_factors(cube, "analytic").matrix


@pytest.mark.parametrize("name", registered())
def test_contract_rows_match_the_matrix_and_inputs_are_untouched(name, cube):
    method = get_method(name)
    before = cube.vertices.copy()
    F = method.matrix(cube)
    assert F.matrix.shape == (cube.n, cube.n) and F.method == name
    assert F.parameters == method.parameters() and F.cost["seconds"] >= 0
    assert np.all(F.self_factors() == 0) and F.matrix.min() >= 0
    for i in (0, cube.n - 1):
        assert np.allclose(method.row(cube, i), F.matrix[i], rtol=1e-12, atol=1e-15)
    assert np.array_equal(cube.vertices, before)
    # the same seed gives the same matrix
    assert np.array_equal(method.matrix(cube).matrix, F.matrix)


@pytest.mark.parametrize("name", registered())
def test_closed_convex_room_rows_sum_to_one(name, cube):
    F = form_factors(cube, name)
    assert np.abs(F.row_sums() - 1).max() < declared(name).row_sum_error


@pytest.mark.parametrize("name", registered())
def test_each_method_is_accurate_at_its_declared_settings(name, cube, cube_reference):
    F = form_factors(cube, name, **declared(name).accurate_knobs)
    assert np.abs(F.matrix - cube_reference).max() < declared(name).accurate_error


def test_centre_point_hemicube_overestimates_close_squares_and_sampling_fixes_it():
    lower, upper = facing_rectangles(1, 1, 1)
    patches = Patches.from_polygons([lower, upper], GREY)
    exact = cf.parallel_rectangles(1, 1, 1)                       # 0.19982
    centre = get_method("hemicube", resolution=64).row(patches, 0)[1]
    assert centre == pytest.approx(0.2395, abs=5e-4)             # the classic proximity error
    errors = [abs(get_method("hemicube", resolution=128, sample_order=k).row(patches, 0)[1]
                  - exact) for k in (1, 2, 4)]
    assert errors[0] > 0.03 and max(errors[1:]) < 2e-3   # order 1 is the centre again
    hybrid = get_method("hybrid", resolution=64, sample_order=4).row(patches, 0)[1]
    assert abs(hybrid - exact) < 1e-3


def _tilted_pair():
    emitter = np.array([[-0.05, -0.05, 0], [0.05, -0.05, 0], [0.05, 0.05, 0], [-0.05, 0.05, 0]])
    c, s = np.cos(0.5), np.sin(0.5)
    turn = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    receiver = np.array([[-0.3, -0.2, 0], [-0.3, 0.25, 0], [0.35, 0.25, 0], [0.35, -0.2, 0]]) \
        @ turn.T + [0.2, 0.1, 1.0]
    patches = Patches.from_polygons([emitter, receiver], GREY)
    exact = point_to_polygon(np.zeros((1, 3)), np.array([[0, 0, 1.0]]), receiver[None])[0]
    return patches, exact


def _slope(counts, errors):
    return -np.polyfit(np.log(counts), np.log(errors), 1)[0]


def test_hemicube_cell_error_falls_at_the_declared_rate():
    patches, exact = _tilted_pair()  # the centre's factor; the emitter is small
    res = [16, 32, 64, 128, 256]
    rms = [np.sqrt(np.mean([(get_method("hemicube", resolution=r, rotate=True, seed=s)
                             .row(patches, 0)[1] - exact) ** 2 for s in range(16)])) for r in res]
    assert 1.0 <= _slope(res, rms) <= 2.0          # declared: resolution^-3/2


def test_nusselt_error_falls_at_the_declared_rate():
    patches, exact = _tilted_pair()
    rays = [64, 256, 1024, 4096]
    rms = [np.sqrt(np.mean([(get_method("nusselt", points=1, rays=r, seed=s)
                             .row(patches, 0)[1] - exact) ** 2 for s in range(24)])) for r in rays]
    assert 0.55 <= _slope(rays, rms) <= 0.95       # declared: rays^-3/4 (stratified)


def test_raycast_sees_partial_occlusion_and_converges_at_the_declared_rate():
    lower, upper = facing_rectangles(1, 1, 1)
    # a blocker covering half the view, facing down and up (a closed thin plate)
    plate_down = np.array([[0.5, -1, 0.5], [0.5, 2, 0.5], [2, 2, 0.5], [2, -1, 0.5]])
    plate_up = plate_down[::-1]
    patches = Patches.from_polygons([lower, upper, plate_down, plate_up], GREY)
    unoccluded = cf.parallel_rectangles(1, 1, 1)
    reference = get_method("raycast", samples=16384, seed=99).row(patches, 0)[1]
    assert 0.25 * unoccluded < reference < 0.75 * unoccluded      # partial, not all or nothing
    samples = [4, 16, 64, 256]
    rms = [np.sqrt(np.mean([(get_method("raycast", samples=k, seed=s).row(patches, 0)[1]
                             - reference) ** 2 for s in range(16)])) for k in samples]
    assert 0.35 <= _slope(samples, rms) <= 0.75    # declared: samples^-1/2
    # the hemicube and the Nusselt analog agree with it
    for name, knobs in (("hemicube", {"resolution": 128, "sample_order": 4}),
                        ("nusselt", {"points": 64, "rays": 1024})):
        assert get_method(name, **knobs).row(patches, 0)[1] == pytest.approx(reference, abs=5e-3)


@pytest.mark.parametrize("name", registered())
def test_transmission_factors_look_through_the_hollow_pyramid(name):
    # the pyramid as a solid shell: back factors are looked up behind its outer faces
    patches = make_patches(load_scene("hollow_pyramid", wall=0.02), max_edge=0.3)
    names = [m.name for m in patches.materials]
    glass = np.flatnonzero(patches.material == names.index("frosted glass"))
    lamp = patches.material == names.index("lamp")
    outer = glass[patches.normals[glass, 2] > 0][0]
    method = get_method(name, **declared(name).accurate_knobs)
    back, front = method.back_row(patches, outer), method.row(patches, outer)
    # from its front an outer wall patch sees the room, never the lamp in the cavity;
    # from its back, through the wall, it sees the lamp as the analytic factor says
    assert front[lamp].sum() == 0
    expected = get_method("analytic").back_row(patches, outer)[lamp].sum()
    assert back[lamp].sum() == pytest.approx(expected, rel=declared(name).back_error)


def test_raycast_is_exact_where_nothing_blocks_with_the_visibility_estimator_only():
    patches = Patches.from_polygons(list(facing_rectangles(1, 1, 1)), GREY)
    exact = cf.parallel_rectangles(1, 1, 1)
    for estimator in ESTIMATORS:
        method = get_method("raycast", estimator=estimator)
        error = abs(method.row(patches, 0)[1] - exact)
        assert method.exact_unoccluded == (error < 1e-9 * exact), estimator


def test_back_factors_are_computed_for_transmitting_patches_only():
    patches = make_patches(load_scene("hollow_pyramid", wall=0.02), max_edge=0.5)
    F = form_factors(patches, "hemicube", resolution=16)
    transmits = patches.transmittance.max(axis=1) > 0
    assert F.back is not None
    assert np.all(F.back[~transmits] == 0) and np.all(F.back[transmits].sum(axis=1) > 0.9)
    assert form_factors(patches, "hemicube", resolution=16, back=False).back is None
    with pytest.raises(FormFactorError, match="back"):
        form_factors(patches, "hemicube", back="sometimes")


@pytest.mark.parametrize("name, knobs, match", [
    ("hemicube", {"resolution": 15}, "even"), ("hemicube", {"sample_order": -1}, "sample_order"),
    ("hybrid", {"switch_ratio": -1}, "switch_ratio"), ("nusselt", {"rays": 0}, "rays"),
    ("raycast", {"samples": 0}, "samples"), ("raycast", {"estimator": "guess"}, "estimator"),
    ("nishita", {"order": 0}, "order"), ("nishita", {"side": "left"}, "side"),
    ("analytic", {"tol": 1.0}, "tol"),
])
def test_bad_knobs_are_named(name, knobs, match):
    with pytest.raises(FormFactorError, match=match):
        get_method(name, **knobs)


def test_saved_form_factors_load_back(tmp_path, cube):
    F = form_factors(cube, "hemicube", resolution=8)
    F.save(tmp_path / "F.npz")
    G = type(F).load(tmp_path / "F.npz")
    assert np.array_equal(F.matrix, G.matrix) and G.method == "hemicube"
    assert G.parameters == F.parameters
    repaired = F.with_rows_normalised().with_reciprocity()
    assert repaired.repairs == ("rows normalised", "reciprocity enforced")
    assert repaired.reciprocity_error() < 1e-14


def test_a_matrix_of_the_wrong_shape_is_a_form_factor_error(cube):
    with pytest.raises(FormFactorError, match=r"shape \(3, 3\), but there are 24 areas"):
        FormFactors(np.zeros((3, 3)), cube.areas, "analytic")
    with pytest.raises(FormFactorError, match=r"back factors have shape \(2, 2\)"):
        FormFactors(np.zeros((24, 24)), cube.areas, "analytic", back=np.zeros((2, 2)))
