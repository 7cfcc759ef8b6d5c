"""build123d shapes to watertight triangle meshes, one B-rep face id per triangle.

Planar faces come out with their exact outline; curved faces are faceted so that no point of
a facet is farther than the chordal ``tolerance`` from the true surface. Solids bounded by
planes and full surfaces of revolution (every build123d primitive) get well-shaped facets
from :mod:`prosim.scene.faceting`; any other solid is faceted by OpenCASCADE (linear
deflection = tolerance), which meets the tolerance but may give thin facets.
"""
from __future__ import annotations

import numpy as np

from ..errors import SceneError
from ..geometry import merge_close_points
from .faceting import ANGULAR_DEFLECTION, facet_solid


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
    """
    if getattr(shape, "wrapped", None) is None:
        raise SceneError(f"solid {name!r} is empty; give it a build123d solid such as Box(1, 1, 1)")
    faces = shape.faces()
    if not faces:
        raise SceneError(f"solid {name!r} has no faces; give it a build123d solid")
    facets = facet_solid(shape, tolerance)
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
    return _occt_facets(shape, shape.faces(), tolerance, name, check=check_sheet)


def _occt_facets(shape, faces, tolerance, name, check=None):
    """OpenCASCADE's BRepMesh at linear deflection ``tolerance``; ``check`` (default
    :func:`check_watertight`) validates the result."""
    from OCP.BRep import BRep_Tool
    from OCP.TopAbs import TopAbs_Orientation
    from OCP.TopLoc import TopLoc_Location

    try:
        shape.mesh(tolerance, ANGULAR_DEFLECTION)
    except Exception as exc:  # OpenCASCADE reports failures as bare exceptions
        raise SceneError(f"solid {name!r} could not be faceted ({exc}); check its geometry") from exc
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
        raise SceneError(f"solid {name!r} is non-manifold: {int(nonmanifold.sum())} edges are shared "
                         f"by more than two faces, e.g. at {where(k)}; fuse touching solids "
                         "into one, or move them apart")
    if flipped.any():
        k = int(np.flatnonzero(flipped)[0])
        raise SceneError(f"solid {name!r} has inconsistently oriented faces, e.g. at {where(k)}; "
                         "rebuild it from build123d primitives")
