"""nishita: exact shadows of convex solids, checked point by point and against brute force."""
import numpy as np
import pytest

from prosim import Patches
from prosim.formfactors import get_method
from prosim.formfactors.analytic import unoccluded_exchange
from prosim.formfactors.nishita import _blocked
from prosim.formfactors.occluders import Occluders
from prosim.formfactors.polygons import point_to_point, point_to_polygon
from prosim.formfactors.sampling import sample_points
from prosim.testing import box_faces
from tests.formfactors.cases import GREY, unit_cube


@pytest.fixture(scope="module")
def boxed():
    return unit_cube(4, inner=0.5)


def test_surfaces_are_sorted_into_a_convex_solid_and_an_enclosure(boxed):
    occluders = Occluders.of(boxed)
    assert len(occluders.convex) == 1 and occluders.other == []
    solid = occluders.convex[0]
    assert len(solid.faces) == 6 and len(solid.corners) == 8
    assert sorted(solid.patches) == list(range(96, boxed.n))
    assert (Occluders.of(boxed).solid_of[:96] == -1).all()           # the room never blocks
    # an open tube in a room is not a convex solid: the room sees through it. Alone, it is:
    # no line of sight between points of it can pass through its open ends
    tube = unit_cube(2)
    keep = [k for k in range(tube.n) if k // 4 not in (0, 1)]     # drop the -x and +x faces
    polygons = [tube.polygons([k])[0][::-1] for k in keep]         # facing out
    room = box_faces(np.full(3, -1.0), np.full(3, 2.0), 2, inward=True)
    occluders = Occluders.of(Patches.from_polygons(polygons + room, GREY))
    assert occluders.convex == [] and len(occluders.other) == 1
    assert len(Occluders.of(Patches.from_polygons(polygons, GREY)).convex) == 1


def test_at_every_point_the_wall_loses_what_the_solid_gains(boxed):
    # seen from one point, the solid's shadows on all the walls add up to what the point sees
    # of the solid itself: exact, so rows sum to one up to a smooth quadrature
    solid = Occluders.of(boxed).convex[0]
    outer = np.arange(96)
    for i in (0, 5, 21):
        others = outer[outer != i]
        shadows = _blocked(boxed, solid, np.full(len(others), i), others, 1) / boxed.areas[i]
        x = boxed.centroids[[i]]
        seen = sum(point_to_polygon(x, boxed.normals[[i]], solid.faces[[f]])[0] for f in range(6))
        assert shadows.sum() == pytest.approx(seen, rel=1e-12)


def test_shadows_match_brute_force_rays_against_the_box(boxed):
    pairs = np.array([[5, 16], [5, 17], [5, 24], [0, 40]])
    exchange, _ = unoccluded_exchange(boxed, pairs[:, 0], pairs[:, 1])
    solid = Occluders.of(boxed).convex[0]
    blocked = _blocked(boxed, solid, pairs[:, 0], pairs[:, 1], 8)
    g = (np.arange(48) + 0.5) / 48
    u, v = (a.ravel() for a in np.meshgrid(g, g, indexing="ij"))
    for (i, j), total, hidden in zip(pairs, exchange, blocked):
        x, y = (_grid(boxed.polygons([k])[0], u, v) for k in (i, j))
        a, b = np.repeat(x, len(y), axis=0), np.tile(y, (len(x), 1))
        kernel = point_to_point(a, boxed.normals[i], b, boxed.normals[j])
        fraction = (kernel * _through_box(a, b, 0.25, 0.75)).sum() / kernel.sum()
        assert 0 < hidden / total < 1 or fraction in (0, 1)
        assert hidden / total == pytest.approx(fraction, abs=5e-3)   # the midpoint grid's error


@pytest.fixture(scope="module")
def resting():
    """A 4 x 4 room with a box standing on its floor (touching it, no shared corners)."""
    lo, hi = np.array([0.3, 0.3, 0.0]), np.array([0.65, 0.65, 0.5])
    polygons = box_faces(np.zeros(3), np.ones(3), 4, inward=True) + box_faces(lo, hi, 2, inward=False)
    return Patches.from_polygons(polygons, GREY), lo, hi


def test_a_box_standing_on_the_floor_is_a_solid_and_its_contact_is_exact(resting):
    patches, lo, hi = resting
    solid = Occluders.of(patches).convex[0]
    # from a point of the floor, in the plane of the box's bottom: every silhouette plane
    # there is the floor itself and the walls' lowest edges lie in it
    i, room = 65, np.arange(96)                                    # floor patch centred (0.125, 0.375)
    others = room[room != i]
    shadows = _blocked(patches, solid, np.full(len(others), i), others, 1) / patches.areas[i]
    x = patches.centroids[[i]]
    seen = sum(point_to_polygon(x, patches.normals[[i]], solid.faces[[f]])[0]
               for f in range(len(solid.faces)))
    assert shadows.sum() == pytest.approx(seen, rel=1e-12)
    # the same with the room cut into triangles (a repeated corner bounds nothing)
    room = box_faces(np.zeros(3), np.ones(3), 4, inward=True)
    halves = [q[[0, 1, 2]] for q in room] + [q[[0, 2, 3]] for q in room]
    cut = Patches.from_polygons(halves + box_faces(lo, hi, 2, inward=False), GREY)
    shadows = _blocked(cut, Occluders.of(cut).convex[0], np.full(191, i), np.delete(np.arange(192), i), 1)
    x = sample_points(cut, [i], 1)[0][0]                          # the one Gauss point
    assert shadows.sum() / cut.areas[i] == pytest.approx(
        sum(point_to_polygon(x, cut.normals[[i]], solid.faces[[f]])[0]
            for f in range(len(solid.faces))), rel=1e-12)
    # a floor patch beside the box and one partly under it, against brute force
    F = get_method("nishita", order=8).matrix(patches)
    assert F.cost["fallback pairs"] == 0
    analytic = get_method("analytic").matrix(patches).matrix
    g = (np.arange(40) + 0.5) / 40
    u, v = (a.ravel() for a in np.meshgrid(g, g, indexing="ij"))
    for i, j in [(65, 16), (65, 41), (65, 52), (69, 0), (69, 19)]:
        x, y = (_grid(patches.polygons([k])[0], u, v) for k in (i, j))
        a, b = np.repeat(x, len(y), axis=0), np.tile(y, (len(x), 1))
        kernel = point_to_point(a, patches.normals[i], b, patches.normals[j])
        fraction = (kernel * _through_box(a, b, lo, hi)).sum() / kernel.sum()
        assert 0.02 < fraction < 0.98                              # partly hidden
        assert 1 - F.matrix[i, j] / analytic[i, j] == pytest.approx(fraction, abs=5e-3)


def test_a_box_merged_into_the_floor_blocks_as_the_closed_box():
    # what CSG makes of a box standing on the floor: no floor under the box, the floor's
    # patches meet the box's corners and the box has no bottom. It is still a convex solid,
    # closed by the floor
    lo, hi = np.array([0.25, 0.25, 0.0]), np.array([0.75, 0.75, 0.5])
    room = box_faces(np.zeros(3), np.ones(3), 4, inward=True)
    room = [p for p in room if not (np.all(p[:, 2] == 0) and np.all((p[:, :2] >= lo[:2]) & (p[:, :2] <= hi[:2])))]
    box = box_faces(lo, hi, 2, inward=False)
    sides = [p for p in box if not np.all(p[:, 2] == 0)]
    open_box, closed_box = (Patches.from_polygons(room + b, GREY) for b in (sides, box))
    method = get_method("nishita", order=3, side="row")
    F, G = method.matrix(open_box), method.matrix(closed_box)
    assert F.cost["fallback pairs"] == 0 and len(Occluders.of(open_box).convex) == 1
    assert np.abs(F.matrix[:92, :92] - G.matrix[:92, :92]).max() < 1e-14
    assert np.abs(F.row_sums() - 1).max() < 3e-4


def test_patches_touching_a_thin_solid_take_its_shadows_from_the_far_side():
    # a lamp set 0.03 deep into the ceiling: from the ceiling beside it the shadow changes
    # within a tenth of a patch, which Gauss points there miss; the patch at the other end
    # of each pair sees it move smoothly
    lo, hi = np.array([0.25, 0.25, 0.97]), np.array([0.75, 0.75, 1.0])
    room = box_faces(np.zeros(3), np.ones(3), 4, inward=True)
    room = [p for p in room if not (np.all(p[:, 2] == 1) and np.all((p[:, :2] >= lo[:2]) & (p[:, :2] <= hi[:2])))]
    lamp = [p for p in box_faces(lo, hi, 2, inward=False) if not np.all(p[:, 2] == 1)]
    patches = Patches.from_polygons(room + lamp, GREY)
    F = get_method("nishita", order=3, side="row").matrix(patches)
    assert F.cost["fallback pairs"] == 0
    assert np.abs(F.row_sums() - 1).max() < 1.5e-3     # 5e-3 integrated beside the lamp
    # the default integrates every pair over its far patch: exactly reciprocal, and close
    auto = get_method("nishita", order=3).matrix(patches)
    assert auto.reciprocity_error() < 1e-14 and np.abs(auto.matrix - F.matrix).max() < 2e-4


def test_where_two_solids_stand_in_the_way_their_shadows_are_joined():
    # lines of sight from one wall to the opposite one pass through either of two boxes;
    # the shadows' overlap is counted once (inclusion-exclusion of the cones)
    boxes = [(np.array([0.2, 0.3, 0.3]), np.array([0.45, 0.7, 0.7])),
             (np.array([0.55, 0.35, 0.25]), np.array([0.8, 0.65, 0.6]))]
    polygons = box_faces(np.zeros(3), np.ones(3), 4, inward=True)
    for lo, hi in boxes:
        polygons += box_faces(lo, hi, 1, inward=False)
    patches = Patches.from_polygons(polygons, GREY)
    F = get_method("nishita", order=8).matrix(patches).matrix
    analytic = get_method("analytic").matrix(patches).matrix
    g = (np.arange(40) + 0.5) / 40
    u, v = (a.ravel() for a in np.meshgrid(g, g, indexing="ij"))
    for i, j in [(45, 55), (46, 50), (46, 54), (47, 53)]:       # the -y wall to the +y wall
        x, y = (_grid(patches.polygons([k])[0], u, v) for k in (i, j))
        a, b = np.repeat(x, len(y), axis=0), np.tile(y, (len(x), 1))
        kernel = point_to_point(a, patches.normals[i], b, patches.normals[j])
        first, second = (_through_box(a, b, lo, hi) for lo, hi in boxes)
        assert first.mean() > 0.02 and second.mean() > 0.02     # both in the way
        fraction = (kernel * (first | second)).sum() / kernel.sum()
        assert 1 - F[i, j] / analytic[i, j] == pytest.approx(fraction, abs=5e-3)


def test_rows_sum_to_one_on_its_own_side_and_the_sides_agree(boxed):
    rows = get_method("nishita", order=3, side="row").matrix(boxed)
    assert np.abs(rows.row_sums() - 1).max() < 5e-5
    lower = get_method("nishita", order=6, side="lower").matrix(boxed)
    higher = get_method("nishita", order=6, side="higher").matrix(boxed)
    assert lower.reciprocity_error() < 1e-14
    # two quadratures of the same exact shadows: they agree, and more so at a higher order
    gap6 = np.abs(lower.matrix - higher.matrix).max()
    gap3 = np.abs(get_method("nishita", order=3, side="lower").matrix(boxed).matrix
                  - get_method("nishita", order=3, side="higher").matrix(boxed).matrix).max()
    assert gap6 < 3e-4 and gap6 < gap3 / 2
    # hidden pairs exchange nothing; pairs nothing stands between keep the analytic factor
    analytic = get_method("analytic").matrix(boxed).matrix
    assert lower.matrix[5, 21] == 0 and analytic[5, 21] > 0
    assert lower.matrix[0, 16] == analytic[0, 16]


def test_surfaces_that_are_not_convex_fall_back_to_rays():
    # the inner box without its top: not a solid any more
    patches = unit_cube(2, inner=0.5)
    top = patches.n - 1
    polygons = [patches.polygons([k])[0] for k in range(patches.n - 1)]
    open_box = Patches.from_polygons(polygons, GREY)
    assert top == open_box.n
    F = get_method("nishita").matrix(open_box)
    assert F.cost["fallback pairs"] > 0 and F.cost["rays"] > 0
    ray = get_method("raycast", samples=16).matrix(open_box)
    assert np.abs(F.matrix - ray.matrix).max() < 1e-12      # the same estimator


def _grid(polygon, u, v):
    return polygon[0] + u[:, None] * (polygon[1] - polygon[0]) + v[:, None] * (polygon[3] - polygon[0])


def _through_box(a, b, lo, hi):
    """(m,) bool: whether each segment a -> b passes through the box [lo, hi] (slabs; lo,
    hi scalars for a cube or (3,) corners)."""
    lo, hi = np.broadcast_to(lo, 3), np.broadcast_to(hi, 3)
    d = b - a
    enter, leave = np.zeros(len(a)), np.ones(len(a))
    for k in range(3):
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (lo[k] - a[:, k]) / d[:, k], (hi[k] - a[:, k]) / d[:, k]
        enter = np.maximum(enter, np.nan_to_num(np.minimum(t1, t2), nan=-np.inf))
        leave = np.minimum(leave, np.nan_to_num(np.maximum(t1, t2), nan=np.inf))
    return enter < leave
