"""Planar polygons in 2-D: signed area, a point inside, constrained triangulation."""
from __future__ import annotations

import numpy as np


def signed_area(ring: np.ndarray) -> float:
    """Area of a (k, 2) polygon, positive when it runs counter-clockwise."""
    x, y = ring[:, 0], ring[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def point_inside(ring: np.ndarray) -> tuple[float, float]:
    """A point strictly inside a simple (k, 2) polygon (shapely's representative point)."""
    from shapely.geometry import Polygon

    p = Polygon(ring).buffer(0).representative_point()
    return (p.x, p.y)


def fill(loops: list[np.ndarray]) -> np.ndarray:
    """Triangulate a polygon with holes using only its own points.

    Parameters
    ----------
    loops : list of (k_i, 2) float
        The outer boundary and the holes, in any orientation.

    Returns
    -------
    (t, 3) int
        Counter-clockwise triangles indexing the concatenated loops. A constrained Delaunay
        triangulation (Shewchuk's Triangle): no slivers beyond what the outline forces, and
        no zero-area triangles where points lie in a row along an edge.
    """
    import triangle as tr

    points, segments, holes = [], [], []
    offset = 0
    outer = int(np.argmax([abs(signed_area(loop)) for loop in loops]))
    for n, loop in enumerate(loops):
        k = len(loop)
        points.append(loop)
        segments.append(np.stack([np.arange(k), (np.arange(k) + 1) % k], axis=1) + offset)
        if n != outer:
            holes.append(point_inside(loop))
        offset += k
    data = {"vertices": np.concatenate(points), "segments": np.concatenate(segments)}
    if holes:
        data["holes"] = np.array(holes)
    out = tr.triangulate(data, "pQ")
    triangles = out.get("triangles", np.zeros((0, 3), int))
    if len(out["vertices"]) != len(data["vertices"]):
        raise ValueError("the outline crosses itself")
    return np.asarray(triangles, dtype=np.int64)
