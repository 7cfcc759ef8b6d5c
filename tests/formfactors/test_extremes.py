"""Form factors at the extremes (issue 7): a correct value or a clear error, never a silent
wrong answer. Against closed forms (Howell's catalogue, mpmath) and invariances."""
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from prosim.errors import ProsimError
from prosim.formfactors import closed_forms as cf
from prosim.formfactors import get_method
from prosim.materials import Material
from prosim.records import Patches

GREY = Material("grey", reflectance=(0.5,) * 3)
METHODS = ["analytic", "nishita", "hemicube", "hybrid", "nusselt", "raycast"]
EXACT = ["analytic", "nishita", "raycast"]      # exact where nothing blocks
SAMPLED = {"hemicube": {"sample_order": 4}, "hybrid": {"sample_order": 4},
           "nusselt": {"points": 16}}


def tolerance(method) -> float:
    """The absolute error in F a sampling method declares: about a hemicube cell's delta
    form factor, or the stratified rays' rays^-3/4 (twice, for the reciprocal pair)."""
    if method.name == "nusselt":
        return 2 * method.rays ** -0.75
    return 1.5 / method.resolution ** 2


def square(side, z, facing_up=True, centre=(0.5, 0.5)):
    cx, cy = centre
    h = side / 2
    corners = [(cx - h, cy - h, z), (cx + h, cy - h, z), (cx + h, cy + h, z), (cx - h, cy + h, z)]
    return np.array(corners if facing_up else corners[::-1], float)


def pair(*polygons):
    return Patches.from_polygons(list(polygons), GREY)


@pytest.mark.parametrize("method", METHODS)
def test_a_scene_a_million_units_out_gives_what_it_gives_at_the_origin(method):
    # Embree's single precision steps 0.06 at 1e6: rays started inside their own patch and
    # hemicube, hybrid and nusselt returned 0 or nonsense until the scene was centred
    near = pair(square(1, 0), square(1, 1, facing_up=False))
    far = pair(square(1, 0) + 1e6, square(1, 1, facing_up=False) + 1e6)
    f = get_method(method)
    assert np.allclose(f.matrix(far).matrix, f.matrix(near).matrix, rtol=1e-9, atol=1e-12)
    if method in EXACT:
        assert f.matrix(far).matrix[0, 1] == pytest.approx(cf.parallel_rectangles(1, 1, 1),
                                                           rel=1e-9)


@pytest.mark.parametrize("method", EXACT)
@pytest.mark.parametrize("gap", [1e-4, 1e4])
def test_plates_a_ten_thousandth_and_ten_thousand_widths_apart(method, gap):
    patches = pair(square(1, 0), square(1, gap, facing_up=False))
    F = get_method(method).matrix(patches).matrix
    assert F[0, 1] == pytest.approx(cf.parallel_rectangles(1, 1, gap), rel=1e-9)


@pytest.mark.parametrize("method", METHODS)
def test_extremes_of_size_and_shape_stay_in_range(method):
    """Strips of aspect 1e4:1, a patch 1e8 times smaller in area than its neighbour, plates
    1e4 widths apart: where a method cannot resolve it, its error stays within its cell
    (hemicube family: an absolute few 1e-3), never NaN, negative or above 1."""
    cases = {
        "strip": (pair(np.array([(0, 0, 0), (1, 0, 0), (1, 1e-4, 0), (0, 1e-4, 0)], float),
                       np.array([(0, 0, 1e-4), (0, 1e-4, 1e-4), (1, 1e-4, 1e-4), (1, 0, 1e-4)],
                                float)), cf.parallel_rectangles(1, 1e-4, 1e-4)),
        "tiny beside huge": (pair(square(1e-4, 0), square(1, 1, facing_up=False)),
                             4 * cf.element_to_rectangle(0.5, 0.5, 1)),
        "far apart": (pair(square(1, 0), square(1, 1e4, facing_up=False)),
                      cf.parallel_rectangles(1, 1, 1e4)),
    }
    for name, (patches, exact) in cases.items():
        f = get_method(method)
        F = f.matrix(patches).matrix
        assert np.isfinite(F).all() and (F >= 0).all() and (F <= 1 + 1e-12).all(), name
        exchange = patches.areas[:, None] * F
        if method in EXACT:
            # the tiny square's factor is the point's to 1e-4 relative (its own size)
            assert F[0, 1] == pytest.approx(exact, rel=1e-4 if name == "tiny beside huge"
                                            else 1e-9), name
            assert exchange[0, 1] == pytest.approx(exchange[1, 0], rel=1e-9), name
        else:
            # a strip as close as it is wide breaks the centre-point assumption (declared)
            assert abs(F[0, 1] - exact) < (0.1 if name == "strip" else tolerance(f)), name
            assert abs(exchange[0, 1] - exchange[1, 0]) <= tolerance(f) * patches.areas.max(), \
                name


def _polygon(draw, centre):
    """A random planar triangle or quad (a parallelogram) about ``centre``."""
    corner = np.array(centre) + draw(st.lists(st.floats(-1, 1), min_size=3, max_size=3))
    u = np.array(draw(st.lists(st.floats(-2, 2), min_size=3, max_size=3)))
    v = np.array(draw(st.lists(st.floats(-2, 2), min_size=3, max_size=3)))
    if draw(st.booleans()):
        return np.array([corner, corner + u, corner + v])
    return np.array([corner, corner + u, corner + u + v, corner + v])


@st.composite
def placements(draw):
    return [_polygon(draw, (0, 0, 0)), _polygon(draw, (draw(st.floats(-3, 3)), 0, 2)),
            _polygon(draw, (0, draw(st.floats(-3, 3)), -2))]


@pytest.mark.parametrize("method", METHODS)
@settings(max_examples=40, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(polygons=placements())
def test_random_polygons_give_factors_in_range_reciprocal_and_finite(method, polygons):
    try:
        patches = Patches.from_polygons(polygons, GREY)
    except ProsimError:
        return                       # a degenerate polygon: refused with a clear error
    # sampling methods with more than the centre point: one point's factor is not
    # reciprocal for patches as close as they are large (the declared sampling error)
    f = get_method(method, **SAMPLED.get(method, {}))
    F = f.matrix(patches).matrix
    assert np.isfinite(F).all() and (F >= 0).all() and (F <= 1 + 1e-12).all()
    assert (F.sum(axis=1) <= 1 + 1e-9).all()
    exchange = patches.areas[:, None] * F
    # polygons may touch or nearly: there the sampling methods' proximity error (worst for
    # patches close to each other, declared) is up to the hybrid's declared 2e-2
    tol = 1e-9 * exchange.max() if method in EXACT else \
        max(tolerance(f), 2e-2) * patches.areas.max()
    assert np.abs(exchange - exchange.T).max() <= tol + 1e-15
