"""build123d shapes to watertight triangle meshes, one B-rep face id per triangle.

Planar faces come out with their exact outline; curved faces are faceted so that no point of
a facet is farther than the chordal ``tolerance`` from the true surface. Solids bounded by
planes and full surfaces of revolution (every build123d primitive) get well-shaped facets
from :mod:`prosim.scene.faceting`; any other solid is faceted by OpenCASCADE (linear
deflection = tolerance), which meets the tolerance but may give thin facets.

Nothing is faceted that could not end well: a shape with a coordinate, size or parameter that
is not finite, or that reaches beyond ``MAX_COORDINATE``, is refused first
(:func:`check_geometry`), then one whose facets at the tolerance would be too many
(:func:`~prosim.scene.faceting.check_facet_count`; and ``MAX_OCC_FACETS`` for OpenCASCADE,
which is far slower).
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import SceneError
from ..geometry import merge_close_points
from .faceting import ANGULAR_DEFLECTION, check_facet_count, facet_solid, round_up

MAX_COORDINATE = 1e7
"""The largest |coordinate| (scene units) a shape may reach. Ten times the scene files'
``MAX_MAGNITUDE`` (1e6 for sizes and placements, so everything a file may say passes); beyond it
lies only a typo or a unit slip (1e9 for 1e-9), whose facets would be absurd, and nan or inf
in a size or placement shows up as a bounding box of +-1.8e308."""
MAX_OCC_FACETS = 200_000
"""The most facets OpenCASCADE's mesher may make for one shape: its time grows faster than the
count (measured: 16 s for 167 000 facets of a cut torus), so more would take minutes."""
OCC_PROBE = 3e-3
"""A shape to be meshed by OpenCASCADE finer than this times its size is first meshed at it
(hundreds to thousands of facets), and the count scaled by probe / tolerance to estimate the
real one: the growth of a doubly curved surface's facets. A singly curved one's grow slower,
as 1 / sqrt(tolerance), but OpenCASCADE's time grows faster than its count there too (16 s for
10 000 facets of a cylinder cut at a slant, at 1e-6 of its size), so the estimate is kept."""


def tessellate(shape, tolerance: float, name: str):
    """Triangulate a closed build123d solid.

    Parameters
    ----------
    shape : build123d Shape (a Solid, or a Compound/Part holding solids)
    tolerance : float
        Chordal tolerance for curved faces, in scene units.
    name : str
        Name used in error messages.

    Returns
    -------
    vertices : (v, 3) float
    triangles : (t, 3) int, outward normals
    face : (t,) int, index of the B-rep face (in ``shape.faces()`` order)

    Raises
    ------
    SceneError
        For an empty, open or non-manifold solid, geometry that is not finite or beyond
        MAX_COORDINATE, or more facets than MAX_FACETS (MAX_OCC_FACETS where OpenCASCADE
        facets it), before any facet is made.
    """
    if getattr(shape, "wrapped", None) is None:
        raise SceneError(f"solid {name!r} is empty; give it a build123d solid such as Box(1, 1, 1)")
    faces = shape.faces()
    if not faces:
        raise SceneError(f"solid {name!r} has no faces; give it a build123d solid")
    check_geometry(shape, name)
    facets = facet_solid(shape, tolerance, name)   # refuses too many facets before any is made
    if facets is not None:
        vertices, triangles, face_of = _drop_collapsed(*facets)
        try:
            check_watertight(vertices, triangles, name)
            return vertices, triangles, face_of
        except SceneError:
            pass  # edges the two faceters see differently: let OpenCASCADE do the whole solid
    return _occt_facets(shape, faces, tolerance, name)


def tessellate_sheet(shape, tolerance: float, name: str):
    """Triangulate an open build123d surface (a sheet) by OpenCASCADE, as :func:`tessellate`
    does a solid; the result may have open edges but must be manifold and consistently
    oriented. Returns (vertices, triangles, face) as :func:`tessellate` does."""
    if getattr(shape, "wrapped", None) is None or not shape.faces():
        raise SceneError(f"sheet {name!r} is empty; give it a build123d Face or Shell")
    check_geometry(shape, name, "sheet")
    check_facet_count(shape, tolerance, name, "sheet")
    return _occt_facets(shape, shape.faces(), tolerance, name, check=check_sheet, what="sheet")


def check_geometry(shape, name: str, what: str = "solid") -> None:
    """Raise SceneError if a vertex, an edge's or a face's parameter range, or the bounding
    box of ``shape`` is not finite, or if it reaches beyond MAX_COORDINATE."""
    from OCP.BRepAdaptor import BRepAdaptor_Curve
    from OCP.BRepTools import BRepTools

    fix = ("check the sizes and placements its shape was built with (a nan or inf in "
           "Box(...), Pos(...), Rot(...), or a division by zero)")
    for vertex in shape.vertices():
        point = (vertex.X, vertex.Y, vertex.Z)
        if not all(map(math.isfinite, point)):
            raise SceneError(f"{what} {name!r} is not finite: it has a corner at "
                             f"{list(point)}; {fix}")
    for edge in shape.edges():
        curve = BRepAdaptor_Curve(edge.wrapped)
        ends = (curve.FirstParameter(), curve.LastParameter())
        if not all(map(math.isfinite, ends)):
            raise SceneError(f"{what} {name!r} is not finite: an edge runs over parameters "
                             f"{list(ends)}; {fix}")
    for face in shape.faces():
        bounds = BRepTools.UVBounds_s(face.wrapped)
        if not all(map(math.isfinite, bounds)):
            raise SceneError(f"{what} {name!r} is not finite: a {face.geom_type.name.lower()} "
                             f"face has parameter bounds {list(bounds)}; {fix}")
    box = shape.bounding_box()
    corners = (box.min.X, box.min.Y, box.min.Z, box.max.X, box.max.Y, box.max.Z)
    if not all(map(math.isfinite, corners)):
        raise SceneError(f"{what} {name!r} is not finite: its bounding box is "
                         f"{[list(corners[:3]), list(corners[3:])]}; {fix}")
    reach = max(map(abs, corners))
    if reach > MAX_COORDINATE:
        raise SceneError(f"{what} {name!r} reaches {reach:.3g} scene units from the origin, "
                         f"beyond MAX_COORDINATE = {MAX_COORDINATE:g}; check the sizes and "
                         "placements its shape was built with, and their units (scenes are "
                         "usually in metres)")


def _occt_facets(shape, faces, tolerance, name, check=None, what="solid"):
    """OpenCASCADE's BRepMesh at linear deflection ``tolerance``; ``check`` (default
    :func:`check_watertight`) validates the result."""
    from OCP.BRep import BRep_Tool
    from OCP.TopAbs import TopAbs_Orientation
    from OCP.TopLoc import TopLoc_Location

    try:
        _check_occt_count(shape, faces, tolerance, name, what)
        shape.mesh(tolerance, ANGULAR_DEFLECTION)
    except SceneError:
        raise
    except Exception as exc:  # OpenCASCADE reports failures as bare exceptions
        raise SceneError(f"{what} {name!r} could not be faceted ({exc}); check its "
                         "geometry") from exc
    points, triangles, face_of = [], [], []
    offset = 0
    for k, face in enumerate(faces):
        location = TopLoc_Location()
        poly = BRep_Tool.Triangulation_s(face.wrapped, location)
        if poly is None:
            raise SceneError(f"solid {name!r}: face {k} could not be triangulated; it may be "
                             "degenerate (zero area)")
        transform = location.Transformation()
        nodes = [poly.Node(i).Transformed(transform) for i in range(1, poly.NbNodes() + 1)]
        points.extend((p.X(), p.Y(), p.Z()) for p in nodes)
        reverse = face.wrapped.Orientation() == TopAbs_Orientation.TopAbs_REVERSED
        for t in poly.Triangles():
            a, b, c = t.Value(1) - 1 + offset, t.Value(2) - 1 + offset, t.Value(3) - 1 + offset
            triangles.append((a, c, b) if reverse else (a, b, c))
            face_of.append(k)
        offset += len(nodes)
    vertices, inverse = merge_close_points(np.array(points))
    vertices, triangles, face_of = _drop_collapsed(vertices, inverse[np.array(triangles)],
                                                   np.array(face_of))
    (check or check_watertight)(vertices, triangles, name)
    return vertices, triangles, face_of


def _occt_count(faces) -> int:
    """Facets OpenCASCADE has made for these faces so far."""
    from OCP.BRep import BRep_Tool
    from OCP.TopLoc import TopLoc_Location

    polys = (BRep_Tool.Triangulation_s(face.wrapped, TopLoc_Location()) for face in faces)
    return sum(poly.NbTriangles() for poly in polys if poly is not None)


def _check_occt_count(shape, faces, tolerance, name, what) -> None:
    """Raise SceneError if OpenCASCADE would make more than MAX_OCC_FACETS facets at
    ``tolerance``: estimated from a mesh at OCC_PROBE times the shape's size."""
    from OCP.BRepTools import BRepTools

    box = shape.bounding_box()
    probe = OCC_PROBE * max(box.size.X, box.size.Y, box.size.Z)
    if tolerance >= probe:
        return
    # a finer mesh left from an earlier use of the shape would be kept, and counted
    BRepTools.Clean_s(shape.wrapped)
    shape.mesh(probe, ANGULAR_DEFLECTION)
    count = _occt_count(faces)
    BRepTools.Clean_s(shape.wrapped)   # the real mesh starts afresh, as if never probed
    estimate = count * probe / tolerance
    if estimate > MAX_OCC_FACETS:
        raise SceneError(f"{what} {name!r} would get about {estimate:.3g} facets from "
                         f"OpenCASCADE at tolerance {tolerance:.3g}, more than MAX_OCC_FACETS = "
                         f"{MAX_OCC_FACETS:,} (its time grows faster than the count: minutes); "
                         f"give a tolerance of at least "
                         f"{round_up(count * probe / MAX_OCC_FACETS):.2g}"
                         + (", or build the solid from whole primitives, which PROSIM facets "
                            "itself" if what == "solid" else ""))


def _drop_collapsed(vertices, triangles, face_of):
    """Drop triangles that lost a corner when coincident points merged."""
    ok = (triangles[:, 0] != triangles[:, 1]) & (triangles[:, 1] != triangles[:, 2]) & \
         (triangles[:, 2] != triangles[:, 0])
    return vertices, triangles[ok], face_of[ok]


def _edge_counts(vertices, triangles):
    """Every undirected edge: (edges (u, 2), use counts (u,), forward uses (u,), where(k))."""
    edges = np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]])
    key = np.sort(edges, axis=1)
    uniq, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    forward = np.bincount(inverse.ravel(), weights=edges[:, 0] < edges[:, 1], minlength=len(uniq))
    return uniq, counts, forward, lambda k: np.round(vertices[uniq[k]].mean(axis=0), 6).tolist()


def check_sheet(vertices, triangles, name: str) -> None:
    """Raise SceneError if a sheet's edge joins more than two facets, or two facets that
    face opposite ways (a sheet may be open)."""
    if len(triangles) == 0:
        raise SceneError(f"sheet {name!r} has no area (all its faces are degenerate)")
    uniq, counts, forward, where = _edge_counts(vertices, triangles)
    bad = (counts > 2) | ((counts == 2) & (forward != 1))
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise SceneError(f"sheet {name!r}: {int(bad.sum())} edges join more than two faces or "
                         f"faces turned opposite ways, e.g. at {where(k)}; make each surface "
                         "its own Sheet, with its faces oriented alike")


def check_watertight(vertices, triangles, name: str) -> None:
    """Raise SceneError if some edge is not shared by exactly two oppositely oriented triangles."""
    if len(triangles) == 0:
        raise SceneError(f"solid {name!r} has no area (all its faces are degenerate)")
    uniq, counts, forward, where = _edge_counts(vertices, triangles)
    open_ = counts == 1
    nonmanifold = counts > 2
    flipped = (counts == 2) & (forward != 1)
    if open_.any():
        k = int(np.flatnonzero(open_)[0])
        raise SceneError(f"solid {name!r} is not closed: {int(open_.sum())} open edges, e.g. at "
                         f"{where(k)}; give a closed solid (a build123d Solid or Part, not a Face "
                         "or an open Shell)")
    if nonmanifold.any():
        k = int(np.flatnonzero(nonmanifold)[0])
        raise SceneError(f"solid {name!r} is non-manifold: {int(nonmanifold.sum())} edges are "
                         f"shared by more than two faces, e.g. at {where(k)}; fuse touching solids "
                         "into one, or move them apart")
    if flipped.any():
        k = int(np.flatnonzero(flipped)[0])
        raise SceneError(f"solid {name!r} has inconsistently oriented faces, e.g. at {where(k)}; "
                         "rebuild it from build123d primitives")
