"""Well-shaped facets for solids bounded by planes, cylinders, cones, spheres and tori.

OpenCASCADE's mesher (the fallback in :mod:`prosim.scene.tessellate`) meets a chordal
tolerance but not a shape criterion: it gives the two circles of a cone different numbers of
points (a zig-zag of needles) and a sphere slivers at its poles. Those facets become patches,
so here every curved face that is a full surface of revolution between two parallels is cut
along its own parameter lines instead:

* rings (parallels) at constant ``v``, each with points at evenly spaced ``u``. Two rings with
  the same count bound planar trapezoids (a surface of revolution is symmetric about the
  meridian plane halfway between two meridians), which become quad patches later;
* on spheres and cones the count halves where the ring radius has halved, so the facets near
  a pole or an apex keep their width instead of closing into needles. A band where the count
  changes is cut into triangles by a "zipper" that walks both rings in order of ``u``;
* planar faces take exactly the points of the curved faces that lie on their edges, and
  a constrained Delaunay triangulation fills them (the outline is kept; meshing into
  patches happens later, region by region).

Chordal tolerance: no facet is farther than ``tolerance`` from the surface; doubly curved
surfaces give half of it to each direction. The ``ANGULAR_DEFLECTION`` caps the angle one
facet spans, as OpenCASCADE's angular deflection does.

The one shape these facets cannot make well is the tip of a narrow cone: three facets meet
there, and each has an angle of about 120 sin(half-angle) degrees at the tip (under 20 for
half-angles under 10 degrees).

A solid with any other face or edge kind (B-splines, ellipses from oblique cuts made by
build123d's own booleans, trimmed curved faces) returns ``None`` and is left to OpenCASCADE.

Before any facet is made, :func:`check_facet_count` estimates the facets from the tolerance
and the faces' radii (a chord of a circle of radius r within ``tolerance`` spans about
``2 acos(1 - tolerance / r)``) and refuses a solid that would get more than ``MAX_FACETS``,
saying which tolerance would do; a face whose size, radius or parameters are not finite is
refused too, so nothing here loops on nan.
"""
from __future__ import annotations

import math
from numbers import Real

import numpy as np

from ..errors import SceneError
from ..geometry import merge_close_points
from ..polygons import fill

ANGULAR_DEFLECTION = 0.35   # radians, the largest angle one facet may span
MAX_FACETS = 1_000_000
"""The most facets one solid may get. Each facet of a curved surface is a planar region of
its own, so at least one patch, and ``make_patches`` makes at most 1 000 000 patches in all
(:data:`prosim.patches.budget.MAX_PATCHES`): a solid with more could never be meshed. Faceting
one at the limit takes 10 to 20 s (measured: a torus, a sphere); a tolerance a hundred times
smaller would take hours."""
REVOLVED_KINDS = ("cylinder", "cone", "sphere", "torus")
TRANSITION_HEIGHT = 0.87    # height of a count-halving band, in segment lengths (equilateral)
HALVING_KINDS = ("sphere", "cone")


def facet_solid(shape, tolerance: float, name: str = "solid"):
    """Facet a closed solid made of planar and revolved faces, or return None.

    Parameters
    ----------
    shape : build123d Shape
    tolerance : float
        Chordal tolerance in scene units.
    name : str
        The solid's name, for error messages.

    Returns
    -------
    None, or (vertices (v, 3) float, triangles (t, 3) int, face (t,) int): triangles ordered
    counter-clockwise seen from outside, ``face`` the index in ``shape.faces()``.

    Raises
    ------
    SceneError
        If the solid would get more than MAX_FACETS facets, or its geometry is not finite
        (:func:`check_facet_count`).
    """
    check_facet_count(shape, tolerance, name)
    faces = shape.faces()
    eps = 1e-8 * max(1.0, _size(shape))  # points closer than this to an edge lie on it
    # curved faces first: the planar faces take the curved faces' points on their edges
    order = sorted(range(len(faces)), key=lambda k: faces[k].geom_type.name == "PLANE")
    pieces = []                       # (face index, points (p, 3), triangles (t, 3))
    curved = None
    for k in order:
        kind = faces[k].geom_type.name.lower()
        if kind == "plane":
            if curved is None:        # every curved face is done by now
                curved = np.concatenate([p for _, p, _ in pieces] or [np.zeros((0, 3))])
            piece = _planar_face(faces[k], curved, eps)
        else:
            piece = _revolved_face(faces[k], kind, tolerance)
        if piece is None:
            return None
        pieces.append((k, *piece))
    offsets = np.cumsum([0] + [len(p) for _, p, _ in pieces])
    vertices, inverse = merge_close_points(np.concatenate([p for _, p, _ in pieces]))
    triangles = np.concatenate([t + o for (_, _, t), o in zip(pieces, offsets)])
    face_of = np.concatenate([np.full(len(t), k) for k, _, t in pieces])
    return vertices, inverse[triangles], face_of


def _size(shape) -> float:
    box = shape.bounding_box()
    return float(max(box.size.X, box.size.Y, box.size.Z))


def _segment_angle(radius: float, tolerance: float) -> float:
    """Largest angle a chord of a circle of ``radius`` may span: within ``tolerance`` of it,
    and no more than the angular deflection."""
    if radius <= tolerance / 2:
        return ANGULAR_DEFLECTION
    return min(ANGULAR_DEFLECTION, 2 * math.acos(1 - tolerance / radius))


def _chord_angle(radius: float, tolerance: float) -> float:
    """:func:`_segment_angle` for the estimates, written to keep its digits when
    ``tolerance / radius`` is far below the float64 epsilon (2 acos(1 - x) = 4 asin(sqrt(x/2)))."""
    if radius <= tolerance / 2:
        return ANGULAR_DEFLECTION
    return min(ANGULAR_DEFLECTION, 4 * math.asin(math.sqrt(tolerance / (2 * radius))))


def _face_measures(face, kind: str):
    """What the facet estimate of one face needs, read once: (kind, du, dv, widest and
    narrowest radius, radius of the generator (inf: straight), area). Raises ValueError naming
    what is not finite."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.BRepTools import BRepTools

    bounds = BRepTools.UVBounds_s(face.wrapped)
    if not all(math.isfinite(b) for b in bounds):
        raise ValueError(f"its {kind} face has parameter bounds {[round(b, 6) for b in bounds]}")
    if kind == "plane":
        return kind, 0.0, 0.0, 0.0, 0.0, math.inf, 0.0
    u0, u1, v0, v1 = bounds
    du, dv = min(u1 - u0, 2 * math.pi), v1 - v0
    if kind in REVOLVED_KINDS:
        rev = _Revolved(BRepAdaptor_Surface(face.wrapped), kind)
        if not (math.isfinite(rev.a) and math.isfinite(rev.b)):
            raise ValueError(f"its {kind} face has radii {rev.a} and {rev.b}")
        radii = rev.rho(np.linspace(v0, v1, 65))
        widest, narrowest = float(radii.max()), float(radii.min())
        if kind == "torus":
            widest = max(widest, abs(rev.a) + abs(rev.b))
        return kind, du, dv, widest, narrowest, rev.curvature_radius, 0.0
    # any other surface (B-spline, extrusion, offset, ...): taken as doubly curved, with
    # the radius of its bounding box
    box = face.bounding_box()
    size = max(box.size.X, box.size.Y, box.size.Z)
    area = face.area
    if not (math.isfinite(size) and math.isfinite(area)):
        raise ValueError(f"its {kind} face is {size} across, of area {area}")
    return kind, 0.0, 0.0, size / 2, size / 2, size / 2, area


def _facets_of(measures, tolerance: float) -> float:
    """About how many facets one face gets at ``tolerance`` (on spheres and tori an upper
    bound: their rings as if none halved)."""
    kind, du, dv, widest, narrowest, generator, area = measures
    if kind == "plane":
        return 0.0
    if kind not in REVOLVED_KINDS:
        side = generator * _chord_angle(generator, tolerance / 2)
        return 2 * area / side ** 2 if side > 0 else math.inf
    doubly = math.isfinite(generator)
    tol_u = tolerance / 2 if doubly else tolerance
    n_u = math.ceil(du / _chord_angle(widest, tol_u))
    n_v = math.ceil(dv / _chord_angle(generator, tol_u)) if doubly else 1
    if kind in HALVING_KINDS:  # the count on the widest ring is rounded up as _revolved_face does
        min_count = 3 if du > 2 * math.pi - 1e-9 else 1
        levels = 60 if narrowest <= 1e-9 * widest else \
            math.floor(math.log2(widest / narrowest) + 1e-9)
        while levels > 0 and math.ceil(n_u / 2 ** levels) < min_count:
            levels -= 1
        n_u = math.ceil(n_u / 2 ** levels) * 2 ** levels
    # a cone's bands where the count halves add at most as many facets again
    return 2.0 * n_u * n_v * (2 if kind == "cone" else 1)


def estimate_facets(shape, tolerance: float) -> list:
    """About how many facets each face of ``shape`` gets at ``tolerance``, made from the
    faces' radii and parameter ranges alone (cheap, and the same for OpenCASCADE's mesher).

    Returns
    -------
    list of (face index, measures, estimate), one per face: ``measures`` as
    :func:`_face_measures` reads them. Raises ValueError if some size, radius or parameter of
    a face is not finite.
    """
    out = []
    for k, face in enumerate(shape.faces()):
        measures = _face_measures(face, face.geom_type.name.lower())
        out.append((k, measures, _facets_of(measures, tolerance)))
    return out


def check_facet_count(shape, tolerance: float, name: str, what: str = "solid",
                      limit: int | None = None) -> None:
    """Raise SceneError if ``shape`` would get more than ``limit`` (MAX_FACETS) facets at
    ``tolerance``, naming the tolerance that would fit, or if its geometry is not finite."""
    limit = MAX_FACETS if limit is None else limit
    if isinstance(tolerance, bool) or not isinstance(tolerance, Real) or \
            not (math.isfinite(tolerance) and tolerance > 0):
        raise SceneError(f"{what} {name!r}: the tolerance is {tolerance!r}; give a small "
                         "positive length such as 0.01")
    try:
        faces = estimate_facets(shape, tolerance)
    except ValueError as exc:
        raise SceneError(f"{what} {name!r} is not finite: {exc}; check the sizes and "
                         "placements its shape was built with (a nan or inf in Box(...), "
                         "Pos(...), Rot(...))") from exc
    total = sum(n for _, _, n in faces)
    if total <= limit:
        return

    def fits(t):
        return sum(_facets_of(m, t) for _, m, _ in faces) <= limit

    _, (kind, _du, _dv, radius, *_), most = max(faces, key=lambda f: f[2])
    head = (f"{what} {name!r} would get about {total:.3g} facets at tolerance {tolerance:.3g}, "
            f"more than MAX_FACETS = {limit:,} (each facet of a curved surface becomes a patch "
            f"at least); the most, about {most:.2g}, on its {kind} face of radius {radius:.3g}")
    size = _size(shape)
    if not fits(size):
        raise SceneError(f"{head}. Even a tolerance as large as the solid ({size:.3g}) would "
                         "not do: make it smaller")
    lo, hi = math.log(tolerance), math.log(size)
    for _ in range(50):
        mid = (lo + hi) / 2
        lo, hi = (lo, mid) if fits(math.exp(mid)) else (mid, hi)
    raise SceneError(f"{head}. Give a tolerance of at least {round_up(math.exp(hi)):.2g}")


def round_up(x: float) -> float:
    """``x`` rounded up to two significant digits: the limits that errors quote stay true."""
    step = 10.0 ** (math.floor(math.log10(x)) - 1)
    return math.ceil(x / step - 1e-9) * step


# curved faces -------------------------------------------------------------------------
class _Revolved:
    """A face of revolution: radius ``rho(v)`` from its axis, the error of a chord along a
    parallel, how far the normal turns along it, and the area of a parameter rectangle."""

    def __init__(self, surface, kind):
        self.kind = kind
        if kind == "cylinder":
            self.a, self.b = surface.Cylinder().Radius(), 0.0
        elif kind == "cone":
            self.a, self.b = surface.Cone().RefRadius(), math.sin(surface.Cone().SemiAngle())
        elif kind == "sphere":
            self.a, self.b = 0.0, surface.Sphere().Radius()
        else:
            self.a, self.b = surface.Torus().MajorRadius(), surface.Torus().MinorRadius()
        # straight generators (v is their length) or circular ones of radius b
        self.curvature_radius = self.b if kind in ("sphere", "torus") else math.inf

    def rho(self, v):
        if self.kind in ("cylinder", "cone"):
            return np.abs(self.a + self.b * v)
        return np.abs(self.a + self.b * np.cos(v))

    def chord_error(self, v, angle):
        """Distance to the surface from the middle of a chord spanning ``angle`` at ``v``."""
        rho, half = self.rho(v), angle / 2
        if self.kind == "cylinder":
            return rho * (1 - np.cos(half))
        if self.kind == "cone":
            return rho * (1 - np.cos(half)) * math.sqrt(1 - self.b ** 2)
        if self.kind == "sphere":
            return self.b - np.sqrt(np.maximum(self.b ** 2 - (rho * np.sin(half)) ** 2, 0))
        return np.abs(self.b - np.hypot(rho * np.cos(half) - self.a, self.b * np.sin(v)))

    def normal_turn(self, v, angle):
        """Angle between the normals at the two ends of that chord."""
        if self.kind == "cylinder":
            horizontal = 1.0
        elif self.kind == "cone":
            horizontal = math.sqrt(1 - self.b ** 2)
        else:
            horizontal = np.abs(np.cos(v))
        return 2 * np.arcsin(np.clip(horizontal * np.sin(angle / 2), 0, 1))

    def area(self, du, v0, v1) -> float:
        """Area of the parameter rectangle [u0, u0 + du] x [v0, v1]."""
        if self.kind in ("cylinder", "cone"):
            return du * (self.a * (v1 - v0) + self.b * (v1 ** 2 - v0 ** 2) / 2)
        return self.b * du * (self.a * (v1 - v0) + self.b * (math.sin(v1) - math.sin(v0)))


def _revolved_face(face, kind, tolerance):
    """Points and triangles (in u, v order) of a full revolved face, or None."""
    from OCP.BRepAdaptor import BRepAdaptor_Surface
    from OCP.BRepTools import BRepTools
    from OCP.TopAbs import TopAbs_Orientation

    if kind not in ("cylinder", "cone", "sphere", "torus"):
        return None
    surface = BRepAdaptor_Surface(face.wrapped)
    rev = _Revolved(surface, kind)
    u0, u1, v0, v1 = BRepTools.UVBounds_s(face.wrapped)
    du = u1 - u0
    if not 0 < du <= 2 * math.pi + 1e-9 or v1 <= v0:
        return None
    if kind == "torus" and rev.a <= rev.b:
        return None  # a self-intersecting (spindle) torus
    # only faces bounded by their parameter rectangle: trimmed faces are left to OpenCASCADE
    if not math.isclose(face.area, rev.area(du, v0, v1), rel_tol=1e-6):
        return None
    closed = du > 2 * math.pi - 1e-9
    min_count = 3 if closed else 1

    # rings along v: evenly spaced by curvature on spheres and tori (each direction gets half
    # the tolerance), the two ends of a straight generator (cylinders, cones)
    if math.isfinite(rev.curvature_radius):
        tol_u = tolerance / 2
        n_v = max(1, math.ceil((v1 - v0) / _segment_angle(rev.curvature_radius, tol_u)))
        rings = [float(v) for v in np.linspace(v0, v1, n_v + 1)]
    else:
        tol_u = tolerance
        rings = [v0, v1]

    def accurate(count, vs):
        angle = du / count
        return bool(np.all(rev.chord_error(vs, angle) <= tol_u) and
                    np.all(rev.normal_turn(vs, angle) <= ANGULAR_DEFLECTION + 1e-12))

    # the count on the widest ring: the smallest that is accurate everywhere on the face
    everywhere = np.linspace(v0, v1, 65)
    n_u = _smallest(lambda n: accurate(n, everywhere), min_count, MAX_FACETS)
    if n_u is None:
        return None
    rho_max = float(rev.rho(everywhere).max())
    pole = 1e-9 * rho_max

    # on spheres and cones the count halves where the radius has halved, as long as the
    # facets stay accurate: "levels" halvings at most
    levels = 0
    if kind in HALVING_KINDS:
        radii = rev.rho(np.array(rings))
        levels = 60 if radii.min() <= pole else \
            math.floor(math.log2(rho_max / radii.min()) + 1e-9)
        while levels > 0 and math.ceil(n_u / 2 ** levels) < min_count:
            levels -= 1
        n_u = math.ceil(n_u / 2 ** levels) * 2 ** levels
    if kind == "cone":
        rings, counts = _cone_rings(rev, v0, v1, n_u, levels, du, tol_u, min_count, pole)
    else:
        counts = [_ring_count(rev, rings, j, n_u, levels, rho_max, pole, accurate)
                  for j in range(len(rings))]
    indices, params, blocks = [], [], []
    offset = 0
    for v, c in zip(rings, counts):
        us = np.array([u0]) if c == 0 else u0 + du * np.arange(c + 1) / c
        blocks.append(np.array([_value(surface, u, v) for u in us]))
        indices.append(np.arange(len(us)) + offset)
        params.append(us)
        offset += len(us)
    points = np.concatenate(blocks)
    tris = [t for j in range(len(rings) - 1)
            for t in _zipper(indices[j], params[j], indices[j + 1], params[j + 1], points,
                             convex=kind != "torus")]
    tris = np.array(tris, dtype=np.int64).reshape(-1, 3)
    if face.wrapped.Orientation() == TopAbs_Orientation.TopAbs_REVERSED:
        tris = tris[:, ::-1]
    return points, tris


def _smallest(ok, start: int, limit: int):
    """The smallest integer n >= start with ok(n), for ok monotone in n; None if there is
    none up to ``limit`` (never ok: a nan)."""
    hi = start
    while not ok(hi):
        if hi > limit:
            return None
        hi *= 2
    lo = start - 1  # not ok (or below the range)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if ok(mid):
            hi = mid
        else:
            lo = mid
    return hi


def _ring_count(rev, rings, j, n_u, levels, rho_max, pole, accurate):
    """Points on ring ``j`` of a sphere, cylinder or torus: ``n_u``, halved where the ring's
    radius has halved (spheres only) if the facets on both sides stay accurate."""
    rho = float(rev.rho(rings[j]))
    if rho <= pole:
        return 0
    near = np.linspace(rings[max(j - 1, 0)], rings[min(j + 1, len(rings) - 1)], 17)
    k, wanted = 0, min(levels, max(0, math.floor(math.log2(rho_max / rho) + 1e-9)))
    while k < wanted and accurate(n_u >> (k + 1), near):
        k += 1
    return n_u >> k


def _cone_rings(rev, v0, v1, n_u, levels, du, tol_u, min_count, pole):
    """Rings and their point counts on a cone, from its wide end to its narrow end or apex.

    The count halves where two things hold: the facets have narrowed to half their width on
    the wide ring, and chords of twice the angle are still within the tolerance. Each change
    of count happens in a band about as high as a facet is wide (between the two rings
    added here), so its triangles are near equilateral; between changes, planar trapezoids.
    The angular deflection bounds the wide ring only: nearer the apex it would forbid any
    halving, and the facets there would be needles.
    """
    cos_a, sin_a = math.sqrt(1 - rev.b ** 2), abs(rev.b)
    wide, narrow = (v0, v1) if rev.rho(v0) >= rev.rho(v1) else (v1, v0)
    rho_max, rho_end = float(rev.rho(wide)), float(rev.rho(narrow))
    side = rev.a + rev.b * (v0 + v1) / 2   # the sign of the radius along the face

    def v_of(rho):
        return (math.copysign(rho, side) - rev.a) / rev.b

    rings, counts = [wide], [n_u]
    c, rho_now = n_u, rho_max
    for k in range(levels):
        half = c // 2
        if half < min_count or 2 * half != c:
            break
        rho_accurate = tol_u / ((1 - math.cos(du / (2 * half))) * cos_a)
        rho_out = min(rho_accurate, rho_max / 2 ** (k + 1), rho_now)
        # the band is TRANSITION_HEIGHT facet widths (on its inner ring) high
        rho_in = rho_out / (1 + TRANSITION_HEIGHT * du * sin_a / half)
        if rho_in <= rho_end + pole:
            break
        if rho_out < rho_now - pole:
            rings.append(v_of(rho_out))
            counts.append(c)
        rings.append(v_of(rho_in))
        counts.append(half)
        c, rho_now = half, rho_in
    rings.append(narrow)
    counts.append(c if rho_end > pole else 0)
    if wide > narrow:
        rings, counts = rings[::-1], counts[::-1]
    return rings, counts


def _value(surface, u, v):
    p = surface.Value(float(u), float(v))
    return p.X(), p.Y(), p.Z()


def _zipper(a, ua, b, ub, points, convex):
    """Triangles between ring ``a`` (lower v) and ring ``b``, walking both in order of u.

    ``a``, ``b`` are point indices into ``points``, ``ua``, ``ub`` their u parameters (a
    pole is a ring of one point). Triangles come out counter-clockwise in the (u, v) plane.
    On a ``convex`` surface (sphere, cone, cylinder) each step takes the diagonal that keeps
    the facets convex, as the true surface is: a dent would hide facets from each other that
    the surface lets see each other (and an enclosure's rows would not sum to one).
    """
    out = []
    i = k = 0
    if len(a) == 1:
        return [(a[0], b[k + 1], b[k]) for k in range(len(b) - 1)]
    if len(b) == 1:
        return [(a[i], a[i + 1], b[0]) for i in range(len(a) - 1)]
    inside = np.concatenate([points[a], points[b]]).mean(axis=0)
    while i < len(a) - 1 or k < len(b) - 1:
        if k == len(b) - 1:
            advance_a = True
        elif i == len(a) - 1:
            advance_a = False
        else:
            advance_a = ua[i + 1] <= ub[k + 1] + 1e-12
            if convex:
                p0, p1, q0, q1 = points[a[i]], points[a[i + 1]], points[b[k]], points[b[k + 1]]
                normal = _cross(p1 - p0, q0 - p0)
                size = np.linalg.norm(normal) * np.linalg.norm(q1 - p0)
                fourth, centre = (q1 - p0) @ normal, (inside - p0) @ normal
                if abs(fourth) > 1e-9 * size:  # not a planar trapezoid: keep it convex
                    advance_a = (fourth > 0) == (centre > 0)
        if advance_a:
            out.append((a[i], a[i + 1], b[k]))
            i += 1
        else:
            out.append((a[i], b[k + 1], b[k]))
            k += 1
    return out


def _cross(a, b) -> np.ndarray:
    """``np.cross`` of two 3-vectors, to the same digits, without its overhead (which was most
    of the time faceting a sphere took)."""
    a0, a1, a2 = a
    b0, b1, b2 = b
    return np.array([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0])


# planar faces ----------------------------------------------------------------------------
def _planar_face(face, curved, eps):
    """The face's outline through the curved faces' points on its edges, triangulated."""
    from OCP.BRepAdaptor import BRepAdaptor_Curve, BRepAdaptor_Surface
    from OCP.GeomAbs import GeomAbs_CurveType
    from OCP.gp import gp_Pnt, gp_Vec
    from OCP.TopAbs import TopAbs_Orientation

    pieces, segments = [], []
    offset = 0
    for edge in face.edges():
        curve = BRepAdaptor_Curve(edge.wrapped)
        t0, t1 = curve.FirstParameter(), curve.LastParameter()
        ends = np.array([_point(curve.Value(t0)), _point(curve.Value(t1))])
        kind = curve.GetType()
        if kind == GeomAbs_CurveType.GeomAbs_Line:
            line = curve.Line()
            origin, direction = _point(line.Location()), _point(line.Direction())
            t = (curved - origin) @ direction
            off = curved - origin - t[:, None] * direction
            on = (np.linalg.norm(off, axis=1) < eps) & (t > t0 + eps) & (t < t1 - eps)
            pts = np.concatenate([ends, curved[on]])
            params = np.concatenate([[t0, t1], t[on]])
            closed = False
        elif kind == GeomAbs_CurveType.GeomAbs_Circle:
            circle = curve.Circle()
            centre = _point(circle.Location())
            axes = circle.Position()
            x, y, z = (_point(axes.XDirection()), _point(axes.YDirection()),
                       _point(axes.Direction()))
            rel = curved - centre
            height = rel @ z
            radial = np.hypot(rel @ x, rel @ y)
            on = (np.abs(height) < eps) & (np.abs(radial - circle.Radius()) < eps)
            angle = np.mod(np.arctan2(rel[on] @ y, rel[on] @ x) - t0, 2 * np.pi) + t0
            closed = t1 - t0 > 2 * np.pi - 1e-9
            keep = np.ones(len(angle), bool) if closed else angle <= t1 + eps / circle.Radius()
            pts, params = curved[on][keep], angle[keep]
            if not closed:
                pts, params = np.concatenate([ends, pts]), np.concatenate([[t0, t1], params])
            if len(pts) < (3 if closed else 2):
                return None
        else:
            return None
        order = np.argsort(params, kind="stable")
        local = np.arange(len(pts)) + offset
        seg = np.stack([local[order][:-1], local[order][1:]], axis=1)
        if closed:
            seg = np.concatenate([seg, [[local[order][-1], local[order][0]]]])
        pieces.append(pts)
        segments.append(seg)
        offset += len(pts)
    points, inverse = merge_close_points(np.concatenate(pieces), 1e-9)
    segments = inverse[np.concatenate(segments)]
    segments = segments[segments[:, 0] != segments[:, 1]]
    loops = _loops(segments)
    if loops is None:
        return None
    # outward normal: du x dv of the plane, flipped for a reversed face
    surface = BRepAdaptor_Surface(face.wrapped)
    p, du, dv = gp_Pnt(), gp_Vec(), gp_Vec()
    surface.D1(surface.FirstUParameter(), surface.FirstVParameter(), p, du, dv)
    normal = np.cross(_point(du), _point(dv))
    if face.wrapped.Orientation() == TopAbs_Orientation.TopAbs_REVERSED:
        normal = -normal
    normal /= np.linalg.norm(normal)
    e1 = np.cross(normal, [1.0, 0, 0] if abs(normal[0]) < 0.9 else [0, 1.0, 0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(normal, e1)
    flat = [points[loop] @ np.stack([e1, e2], axis=1) for loop in loops]
    try:
        tris = fill(flat)
    except ValueError:
        return None
    if len(tris) == 0:
        return None
    return points, np.concatenate(loops)[tris]


def _point(p):
    return np.array([p.X(), p.Y(), p.Z()])


def _loops(segments):
    """Chain undirected segments into closed loops of point indices, or None."""
    neighbours: dict[int, list[int]] = {}
    for a, b in segments:
        neighbours.setdefault(int(a), []).append(int(b))
        neighbours.setdefault(int(b), []).append(int(a))
    if any(len(n) != 2 for n in neighbours.values()):
        return None
    loops, seen = [], set()
    for start in neighbours:
        if start in seen:
            continue
        loop, previous, current = [start], None, start
        seen.add(start)
        while True:
            a, b = neighbours[current]
            nxt = b if a == previous else a
            if nxt == start:
                break
            if nxt in seen:
                return None
            loop.append(nxt)
            seen.add(nxt)
            previous, current = current, nxt
        loops.append(np.array(loop))
    return loops
