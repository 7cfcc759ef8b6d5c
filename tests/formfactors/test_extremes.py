"""Form factors at the extremes (issue 7): a correct value or a clear error, never a silent
wrong answer. Against closed forms (Howell's catalogue, mpmath) and invariances."""
import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from prosim.errors import ProsimError
from prosim.formfactors import closed_forms as cf
from prosim.formfactors import METHODS, get_method
from prosim.materials import Material
from prosim.records import Patches

GREY = Material("grey", reflectance=(0.5,) * 3)


def registered() -> list[str]:
    """The registered methods' names: what the tests of every method run over."""
    return sorted(METHODS)


def exact_methods() -> list[str]:
    """The registered methods exact (at their defaults) where nothing blocks."""
    return [name for name in registered() if get_method(name).exact_unoccluded]


def sampled_knobs(name) -> dict | None:
    """The knobs that give method ``name`` several sample points a patch (None: none)."""
    assert METHODS[name].declared is not None, f"{name} declares no accuracy"
    return METHODS[name].declared.sampled_knobs


def square(side, z, facing_up=True, centre=(0.5, 0.5)):
    cx, cy = centre
    h = side / 2
    corners = [(cx - h, cy - h, z), (cx + h, cy - h, z), (cx + h, cy + h, z), (cx - h, cy + h, z)]
    return np.array(corners if facing_up else corners[::-1], float)


def pair(*polygons):
    return Patches.from_polygons(list(polygons), GREY)


@pytest.mark.parametrize("method", registered())
def test_a_scene_a_million_units_out_gives_what_it_gives_at_the_origin(method):
    # Embree's single precision steps 0.06 at 1e6: rays started inside their own patch and
    # hemicube, hybrid and nusselt returned 0 or nonsense until the scene was centred
    near = pair(square(1, 0), square(1, 1, facing_up=False))
    far = pair(square(1, 0) + 1e6, square(1, 1, facing_up=False) + 1e6)
    f = get_method(method)
    assert np.allclose(f.matrix(far).matrix, f.matrix(near).matrix, rtol=1e-9, atol=1e-12)
    if f.exact_unoccluded:
        assert f.matrix(far).matrix[0, 1] == pytest.approx(cf.parallel_rectangles(1, 1, 1),
                                                           rel=1e-9)


@pytest.mark.parametrize("method", exact_methods())
@pytest.mark.parametrize("gap", [1e-4, 1e4])
def test_plates_a_ten_thousandth_and_ten_thousand_widths_apart(method, gap):
    patches = pair(square(1, 0), square(1, gap, facing_up=False))
    F = get_method(method).matrix(patches).matrix
    assert F[0, 1] == pytest.approx(cf.parallel_rectangles(1, 1, gap), rel=1e-9)


@pytest.mark.parametrize("method", registered())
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
        if f.exact_unoccluded:
            # the tiny square's factor is the point's to 1e-4 relative (its own size)
            assert F[0, 1] == pytest.approx(exact, rel=1e-4 if name == "tiny beside huge"
                                            else 1e-9), name
            assert exchange[0, 1] == pytest.approx(exchange[1, 0], rel=1e-9), name
        else:
            # a strip as close as it is wide breaks the centre-point assumption (declared)
            error = f.declared_error()
            assert abs(F[0, 1] - exact) < (0.1 if name == "strip" else error), name
            assert abs(exchange[0, 1] - exchange[1, 0]) <= error * patches.areas.max(), name


def _polygon(draw, centre):
    """A random planar triangle or quad (a parallelogram) about ``centre``."""
    corner = np.array(centre) + draw(st.lists(st.floats(-1, 1), min_size=3, max_size=3))
    u = np.array(draw(st.lists(st.floats(-2, 2), min_size=3, max_size=3)))
    v = np.array(draw(st.lists(st.floats(-2, 2), min_size=3, max_size=3)))
    if draw(st.booleans()):
        return np.array([corner, corner + u, corner + v])
    return np.array([corner, corner + u, corner + u + v, corner + v])


def cuts_through(a, b, eps=1e-9) -> bool:
    """Does polygon b pass through polygon a, not just touch it: b has corners on both
    sides of a's plane, and where it crosses that plane it meets a (its inside or its
    edge: an interpenetration or a T-junction)? Patches of an environment never do."""
    from shapely.geometry import LineString, Polygon

    normal = np.cross(a[1] - a[0], a[2] - a[0])
    if not np.linalg.norm(normal) > 0:
        return False                 # degenerate: Patches refuses it with a clear error
    normal /= np.linalg.norm(normal)
    side = (b - a[0]) @ normal
    scale = eps * max(np.ptp(a, axis=0).max(), np.ptp(b, axis=0).max())
    if not (side.max() > scale and side.min() < -scale):
        return False
    crossing = [b[k] + (b[k + 1 - len(b)] - b[k]) * side[k] / (side[k] - side[k + 1 - len(b)])
                for k in range(len(b)) if side[k] * side[k + 1 - len(b)] < 0]
    crossing += [b[k] for k in range(len(b)) if abs(side[k]) <= scale]
    u = (a[1] - a[0]) / np.linalg.norm(a[1] - a[0])
    v = np.cross(normal, u)
    flat = lambda points: [((p - a[0]) @ u, (p - a[0]) @ v) for p in points]
    return len(crossing) >= 2 and LineString(flat(crossing)).intersects(Polygon(flat(a)))


@st.composite
def placements(draw):
    """Three polygons that may touch or nearly, but do not cut through one another. (Where
    one does, the sampling methods' quadrature over it straddles the edge of what it sees:
    hypothesis found a T-junction where hybrid's exchange is 0.10 against 0.20, so the
    methods' declared accuracy covers environments only.)"""
    polygons = [_polygon(draw, (0, 0, 0)), _polygon(draw, (draw(st.floats(-3, 3)), 0, 2)),
                _polygon(draw, (0, draw(st.floats(-3, 3)), -2))]
    assume(not any(cuts_through(a, b) for a in polygons for b in polygons if a is not b))
    return polygons


@pytest.mark.parametrize("method", registered())
@settings(max_examples=40, derandomize=True, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(polygons=placements())
def test_random_polygons_give_factors_in_range_reciprocal_and_finite(method, polygons):
    try:
        patches = Patches.from_polygons(polygons, GREY)
    except ProsimError:
        return                       # a degenerate polygon: refused with a clear error
    # sampling methods with more than the centre point: one point's factor is not
    # reciprocal for patches as close as they are large (the declared sampling error)
    f = get_method(method, **(sampled_knobs(method) or {}))
    F = f.matrix(patches).matrix
    assert np.isfinite(F).all() and (F >= 0).all() and (F <= 1 + 1e-12).all()
    assert (F.sum(axis=1) <= 1 + 1e-9).all()
    exchange = patches.areas[:, None] * F
    # polygons may touch or nearly: there the sampling methods' proximity error (worst for
    # patches close to each other, declared) is up to the hybrid's declared 2e-2
    tol = 1e-9 * exchange.max() if f.exact_unoccluded else \
        max(f.declared_error(), 2e-2) * patches.areas.max()
    assert np.abs(exchange - exchange.T).max() <= tol + 1e-15


FLOOR = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)]
TOUCHING = {     # the floor square and a second square, facing it, that touches it
    "along an edge": [(0, 1, 0), (0, 1, 1), (0, 0, 1), (0, 0, 0)],
    "along half an edge": [(0, 0.5, 0), (0, 0.5, 1), (0, 0, 1), (0, 0, 0)],
    "at a corner": [(1, 1, 0), (2, 1, 0), (2, 1, 1), (1, 1, 1)],
}


@pytest.mark.parametrize("method", registered())
@pytest.mark.parametrize("where", TOUCHING)
def test_patches_touching_along_an_edge_or_at_a_corner(method, where):
    """Against the rectilinear closed form: the exact methods to 1e-9; the sampling ones
    within the declared proximity error of their defaults (2e-2: one point's view of a
    patch it touches is not the patch's), and within 2e-3 with 16 sample points on each
    patch (measured at full quality: 3e-4 hemicube, 8e-4 nusselt, 1e-6 hybrid)."""
    patches = pair(np.array(FLOOR, float), np.array(TOUCHING[where], float))
    exact = cf.rectilinear_polygons(*patches.polygons([0, 1]))        # A_i F_ij
    for knobs, proximity in ([{}, 2e-2], [sampled_knobs(method), 2e-3]):
        if knobs is None:
            continue
        f = get_method(method, **knobs)
        exchange = patches.areas * f.matrix(patches).matrix[[0, 1], [1, 0]]
        if f.exact_unoccluded:
            assert exchange == pytest.approx([exact, exact], rel=1e-9)
            continue
        # of the larger area; nusselt's rays add their noise (16 points: a quarter of one's)
        allowed = max(proximity, f.declared_error() / (4 if knobs else 1)) * patches.areas.max()
        assert np.abs(exchange - exact).max() <= allowed, knobs


@pytest.mark.parametrize("method", registered())
def test_coplanar_patches_touching_along_an_edge_exchange_nothing(method):
    beside = np.array(FLOOR, float) + (1, 0, 0)
    F = get_method(method).matrix(pair(np.array(FLOOR, float), beside)).matrix
    assert np.array_equal(F, np.zeros((2, 2)))


@pytest.mark.parametrize("method", registered())
def test_nearly_grazing_plates_a_thousandth_apart_and_two_widths_aside(method):
    """F is 4.6e-9: the exact methods get it to 1e-6 relative (their declared accuracy at the
    extremes); a hemicube cell or a ray cannot see so thin a view (they give 0), which is
    within their declared absolute error."""
    patches = pair(np.array(FLOOR, float),
                   np.array([(3, 0, 1e-3), (3, 1, 1e-3), (4, 1, 1e-3), (4, 0, 1e-3)], float))
    exact = cf.rectilinear_polygons(*patches.polygons([0, 1])) / patches.areas[0]
    f = get_method(method)
    F = f.matrix(patches).matrix
    assert np.isfinite(F).all() and (F >= 0).all()
    if f.exact_unoccluded:
        assert F[0, 1] == pytest.approx(exact, rel=1e-6)
    else:
        assert abs(F[0, 1] - exact) <= f.declared_error()


def hinge(length, degrees):
    """Two strips of width 1 and ``length`` sharing a long edge, at an included angle."""
    a = np.radians(degrees)
    d = np.array([np.cos(a), 0, np.sin(a)])
    return pair(np.array([(0, 0, 0), (1, 0, 0), (1, length, 0), (0, length, 0)], float),
                np.array([(0, 0, 0), (0, length, 0), d + (0, length, 0), d], float))


ANGLES = [90, 170, 179, 179.9, 179.99]


@pytest.mark.parametrize("method", exact_methods())
def test_nearly_coplanar_hinged_strips_follow_the_crossed_strings(method):
    """Long strips at an included angle near 180 degrees (F down to 4e-9) against Hottel's
    crossed strings, F = 1 - sin(angle / 2), exact for infinite strips. The strips' ends
    cost a relative 0.49 / length (measured), the same from 179 degrees on, so the ratio to
    the 2D value stays put as the angle nears 180: digits lost to cancellation would move
    it (at length 1e4 and 179.99 degrees they do, by 2e-4 of F = 4e-9, within the 1e-12
    absolute that ``analytic`` declares)."""
    f = get_method(method)
    for length in (1e2, 1e3):
        ratios = np.array([f.matrix(hinge(length, deg)).matrix[0, 1] / (1 - np.sin(np.radians(deg) / 2))
                           for deg in ANGLES])
        assert np.all(np.abs(ratios - 1) <= 1 / length), (length, ratios)
        assert np.abs(ratios[2:] - ratios[2]).max() <= 1e-5, (length, ratios)


@pytest.mark.parametrize("method", registered())
def test_nearly_coplanar_squares_hinged_stay_within_tolerance_of_analytic(method):
    f = get_method(method)
    for deg in ANGLES:
        patches = hinge(1.0, deg)
        exact = get_method("analytic").matrix(patches).matrix
        F = f.matrix(patches).matrix
        assert np.isfinite(F).all() and (F >= 0).all()
        allowed = 1e-9 * exact.max() if f.exact_unoccluded else max(2e-2, f.declared_error())
        assert np.abs(F - exact).max() <= allowed, deg


@pytest.mark.parametrize("method", registered())
def test_single_precision_corners_are_computed_in_double(method):
    """float32 corners (what a GPU mesh or a file may hold) become float64 patches: the
    factors are those of the rounded corners, not of float32 arithmetic."""
    single = [square(1, 0).astype(np.float32), square(1, 0.3, facing_up=False).astype(np.float32)]
    patches = pair(*single)
    assert patches.vertices.dtype == np.float64
    double = pair(*[p.astype(np.float64) for p in single])
    f = get_method(method)
    assert np.array_equal(f.matrix(patches).matrix, f.matrix(double).matrix)
    if f.exact_unoccluded:
        assert f.matrix(patches).matrix[0, 1] == pytest.approx(
            cf.parallel_rectangles(1, 1, float(np.float32(0.3))), rel=1e-9)


def test_a_polygon_through_another_is_told_from_one_that_touches_it():
    floor = np.array(FLOOR, float)
    t_junction = np.array([(0, 0, -1), (0, 0, 0.5), (1, 0, 0.5), (1, 0, -1)], float)
    assert cuts_through(floor, t_junction)            # the floor's edge lies inside it
    assert not cuts_through(floor, np.array(TOUCHING["along an edge"], float))
    assert not cuts_through(floor, t_junction + (0, -0.1, 0))    # crosses the plane, apart
    assert cuts_through(floor, t_junction + (0, 0.5, 0))          # through the middle
