"""Shapes that could not be faceted well are refused at once, naming the solid, the value and
the limit: nan or inf in a size or placement, coordinates beyond MAX_COORDINATE, tolerances
so small that the facets would be millions (MAX_FACETS, MAX_OCC_FACETS)."""

import build123d as bd
import pytest

from prosim import SceneError
from prosim.scene import Body, Sheet, faceting
from prosim.scene.faceting import facet_solid
from prosim.scene.tessellate import tessellate
from tests.helpers import RED, box_room

NAN, INF = float("nan"), float("inf")
UP = bd.Pos(0, 0, 1)


def _cut_sphere():
    # a sphere with a slanted notch: trimmed faces, so OpenCASCADE facets it
    return UP * (bd.Sphere(0.3) - bd.Pos(0.2, 0, 0) * bd.Rot(20, 10, 0) * bd.Box(0.2, 0.2, 0.2))


def _slanted_cylinder():
    return UP * (bd.Cylinder(0.3, 1) - bd.Pos(0, 0, 0.5) * bd.Rot(30, 0, 0) * bd.Box(1, 1, 0.4))


def _curtain():
    return UP * bd.Cylinder(0.3, 0.5).faces().filter_by(bd.GeomType.CYLINDER)[0]


NOT_FINITE = r"solid 'thing' is not finite: .*(corner|parameter).*nan|inf"
# (id, shape, tolerance, what the message must say)
SOLIDS = [
    ("torus major nan", lambda: UP * bd.Torus(NAN, 0.1), 0.01, NOT_FINITE),
    ("torus minor nan", lambda: UP * bd.Torus(0.3, NAN), 0.01, NOT_FINITE),
    ("sphere nan", lambda: UP * bd.Sphere(NAN), 0.01, NOT_FINITE),
    ("sphere inf", lambda: UP * bd.Sphere(INF), 0.01, NOT_FINITE),
    ("cylinder radius nan", lambda: UP * bd.Cylinder(NAN, 0.3), 0.01, NOT_FINITE),
    ("cone top radius nan", lambda: UP * bd.Cone(0.2, NAN, 0.3), 0.01, NOT_FINITE),
    ("box side nan", lambda: UP * bd.Box(NAN, 0.3, 0.3), 0.01, NOT_FINITE),
    ("box side inf", lambda: UP * bd.Box(INF, 0.3, 0.3), 0.01, NOT_FINITE),
    ("placed at x = inf", lambda: bd.Pos(INF, 0, 1) * bd.Box(0.3, 0.3, 0.3), 0.01,
     r"solid 'thing' is not finite: it has a corner at \[inf, -0\.15, 1\.15\]"),
    ("placed at x = nan", lambda: bd.Pos(NAN, 0, 1) * bd.Box(0.3, 0.3, 0.3), 0.01,
     r"solid 'thing' is not finite: it has a corner at \[nan, -0\.15, 1\.15\]"),
    ("rotated by nan", lambda: UP * bd.Rot(NAN, 0, 0) * bd.Box(0.3, 0.3, 0.3), 0.01, NOT_FINITE),
    ("scaled by nan", lambda: UP * bd.Box(0.3, 0.3, 0.3).scale(NAN), 0.01, NOT_FINITE),
    ("placed 1e9 away", lambda: bd.Pos(1e9, 0, 1) * bd.Box(0.3, 0.3, 0.3), 0.01,
     r"solid 'thing' reaches 1e\+09 scene units from the origin, beyond MAX_COORDINATE = 1e\+07"),
    ("sphere of radius 1e9", lambda: UP * bd.Sphere(1e9), 0.01,
     r"solid 'thing' reaches 1e\+09 .*MAX_COORDINATE = 1e\+07"),
    ("sphere of radius 1e5", lambda: UP * bd.Sphere(1e5), 0.01,
     r"solid 'thing' would get about 1\.22e\+08 facets at tolerance 0\.01, more than MAX_FACETS "
     r"= 1,000,000.*sphere face of radius 1e\+05\. Give a tolerance of at least 1\.1$"),
    ("sphere, tolerance 1e-7", lambda: UP * bd.Sphere(0.1), 1e-7,
     r"solid 'thing' would get about 1\.29e\+07 facets at tolerance 1e-07, more than MAX_FACETS "
     r"= 1,000,000.*sphere face of radius 0\.1\. Give a tolerance of at least 1\.1e-06$"),
    ("sphere, tolerance 1e-6", lambda: UP * bd.Sphere(0.3), 1e-6,
     r"'thing' would get about 3\.53e\+06 facets at tolerance 1e-06.*MAX_FACETS.*at least "
     r"3\.2e-06$"),
    ("cylinder, tolerance 1e-13", lambda: UP * bd.Cylinder(0.1, 0.3), 1e-13,
     r"'thing' would get about 4\.44e\+06 facets at tolerance 1e-13.*cylinder face of radius "
     r"0\.1\. Give a tolerance of at least 2e-12"),
    ("cone, tolerance 1e-12", lambda: UP * bd.Cone(0.1, 0.02, 0.3), 1e-12,
     r"'thing' would get about 2\.81e\+06 facets at tolerance 1e-12.*cone face of radius 0\.1\. "
     r"Give a tolerance of at least 7\.9e-12"),
    ("torus, tolerance 1e-6", lambda: UP * bd.Torus(0.3, 0.1), 1e-6,
     r"'thing' would get about 3\.95e\+06 facets at tolerance 1e-06.*torus face of radius 0\.4\. "
     r"Give a tolerance of at least 4e-06"),
    ("cut sphere (OpenCASCADE), tolerance 1e-5", _cut_sphere, 1e-5,
     r"'thing' would get about 1(\.\d+)?e\+06 facets from OpenCASCADE at tolerance 1e-05, more "
     r"than MAX_OCC_FACETS = 200,000.*at least 5\.\de-05, or build the solid from whole "
     r"primitives"),
    ("slanted cylinder (OpenCASCADE), tolerance 1e-7", _slanted_cylinder, 1e-7,
     r"'thing' would get about 5\.\d+e\+06 facets from OpenCASCADE at tolerance 1e-07.*"
     r"MAX_OCC_FACETS = 200,000.*at least 2\.\de-06"),
]

SHEETS = [
    ("sheet placed at nan", lambda: bd.Pos(NAN, 0, 0) * _curtain(), 0.01,
     r"sheet 'thing' is not finite: it has a corner at \[nan"),
    ("sheet 1e9 away", lambda: bd.Pos(0, 1e9, 0) * _curtain(), 0.01,
     r"sheet 'thing' reaches 1e\+09 .*MAX_COORDINATE"),
    ("curved sheet, tolerance 1e-9", _curtain, 1e-9,
     r"sheet 'thing' would get about 2\.\d+e\+08 facets from OpenCASCADE at tolerance 1e-09.*"
     r"MAX_OCC_FACETS = 200,000.*at least 1\.\de-06$"),
]


@pytest.mark.parametrize("shape, tolerance, message", [c[1:] for c in SOLIDS],
                         ids=[c[0] for c in SOLIDS])
def test_bad_solids_are_refused_before_faceting(shape, tolerance, message):
    with pytest.raises(SceneError, match=message):
        box_room([Body(shape(), RED, "thing")], tolerance=tolerance).build()


@pytest.mark.parametrize("shape, tolerance, message", [c[1:] for c in SHEETS],
                         ids=[c[0] for c in SHEETS])
def test_bad_sheets_are_refused_before_faceting(shape, tolerance, message):
    with pytest.raises(SceneError, match=message):
        box_room([Sheet(shape(), RED, "thing")], tolerance=tolerance).build()


def test_a_body_moved_to_infinity_is_refused():
    body = Body(bd.Box(0.2, 0.2, 0.2), RED, "mover").moved(bd.Pos(0, INF, 1))
    with pytest.raises(SceneError, match=r"solid 'mover' is not finite: .*\[-0\.1, inf, 1\.1\]"):
        box_room([body]).build()


@pytest.mark.parametrize("tolerance", [NAN, INF, 0.0, -0.01, "0.01", None, True],
                         ids=["nan", "inf", "zero", "negative", "string", "None", "bool"])
def test_faceting_refuses_a_tolerance_that_is_not_a_positive_length(tolerance):
    with pytest.raises(SceneError, match=r"solid 'ball': the tolerance is .*; give a small "
                                         r"positive length"):
        tessellate(bd.Sphere(0.2), tolerance, "ball")


def test_faceting_a_nan_torus_directly_does_not_hang():
    with pytest.raises(SceneError, match=r"solid 'solid' is not finite: its torus face"):
        facet_solid(bd.Torus(NAN, 0.1), 0.01)


def test_a_tolerance_just_large_enough_still_facets(monkeypatch):
    # a smaller bound than MAX_FACETS, so that what it lets through facets in a moment
    monkeypatch.setattr(faceting, "MAX_FACETS", 20_000)
    with pytest.raises(SceneError, match="MAX_FACETS = 20,000") as refused:
        tessellate(bd.Sphere(0.1), 1e-6, "ball")
    enough = float(str(refused.value).rsplit("at least ", 1)[1])
    vertices, triangles, _ = tessellate(bd.Sphere(0.1), enough, "ball")
    assert 5_000 < len(triangles) <= 20_000
    with pytest.raises(SceneError, match=f"at least {enough:.2g}"):
        tessellate(bd.Sphere(0.1), enough * 0.9, "ball")


def test_ordinary_curved_solids_are_not_refused():
    for shape in (bd.Sphere(0.3), bd.Torus(0.3, 0.1), bd.Cone(0.2, 0.05, 0.3),
                  bd.Cylinder(0.1, 0.5)):
        _, triangles, _ = tessellate(UP * shape, 1e-3, "fine")
        assert 0 < len(triangles) < 100_000
