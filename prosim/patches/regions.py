"""Planar regions of a scene surface and the straight chains that bound them.

A *region* is a connected set of coplanar scene triangles of one material: a wall with a
window cut-out is one region with a hole, a curved surface is one region per facet. Region
boundaries are split at every corner (a change of direction, or of the pair of regions on
either side) into straight *chains*. Each chain is shared by exactly two regions, and both
mesh it with the same points, which is what makes neighbouring patches share vertices.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry import union_find
from ..polygons import signed_area
from ..records import Scene

COPLANAR = 1e-9  # relative to the scene size: the distance that counts as "in the plane"


@dataclass
class Region:
    """One planar region.

    Attributes
    ----------
    material : int
    normal : (3,) float, unit, into the air
    origin : (3,) float, a point of the plane
    axes : (2, 3) float, orthonormal in-plane basis with axes[0] x axes[1] = normal
    triangles : (k,) int, the scene triangles it is made of
    loops : list of list of int
        Each loop is the sequence of corner vertex ids (scene vertices), counter-clockwise
        around the normal for the outer boundary, clockwise for holes.
    imprints : list of (2, 2) float
        Segments inside the region (in its plane coordinates) that patch edges must follow:
        where a sheet stands on it, so no patch lies on both sides of the sheet.
    """

    index: int
    material: int
    normal: np.ndarray
    origin: np.ndarray
    axes: np.ndarray
    triangles: np.ndarray
    loops: list = field(default_factory=list)
    area: float = 0.0
    imprints: list = field(default_factory=list)   # (2, 2) uv segments the mesh must follow

    def to_2d(self, points: np.ndarray) -> np.ndarray:
        """(m, 3) points in the plane -> (m, 2) coordinates."""
        return (np.asarray(points) - self.origin) @ self.axes.T

    def to_3d(self, uv: np.ndarray) -> np.ndarray:
        return self.origin + np.asarray(uv) @ self.axes


@dataclass
class Chain:
    """A straight piece of boundary between two regions, from corner ``a`` to corner ``b``.

    ``params`` are the interior subdivision points as fractions in (0, 1) from ``a``.
    """

    a: int
    b: int
    regions: tuple[int, int]
    length: float
    params: np.ndarray = field(default_factory=lambda: np.zeros(0))


def find_regions(scene: Scene):
    """Split a scene surface into planar regions and the chains between them.

    Returns
    -------
    regions : list of Region
    chains : dict mapping (min corner, max corner) -> Chain
    triangle_region : (t,) int
    """
    V, T = scene.vertices, scene.triangles
    scale = float(np.ptp(V, axis=0).max())
    eps = COPLANAR * scale
    cross = np.cross(V[T[:, 1]] - V[T[:, 0]], V[T[:, 2]] - V[T[:, 0]])
    doubled = np.linalg.norm(cross, axis=1)
    degenerate = doubled <= 1e-12 * scale * scale
    normal = cross / np.where(degenerate, 1.0, doubled)[:, None]

    # half-edges and their twins
    half = np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]])
    tri_of = np.tile(np.arange(len(T)), 3)
    key = np.sort(half, axis=1)
    order = np.lexsort((key[:, 1], key[:, 0]))
    sk = key[order]
    same = np.all(sk[1:] == sk[:-1], axis=1)
    pairs = np.stack([order[:-1][same], order[1:][same]], axis=1)  # manifold: at most 2 each

    # join coplanar neighbours of one material; regions are numbered by their first triangle
    material = scene.triangle_material
    joined = []
    for h1, h2 in pairs:
        s, t = tri_of[h1], tri_of[h2]
        if material[s] != material[t]:
            continue
        if not (degenerate[s] or degenerate[t]):
            if normal[s] @ normal[t] <= 0:
                continue
            # each triangle's vertices must lie on the other's plane
            if np.abs((V[T[t]] - V[T[s][0]]) @ normal[s]).max() > eps or \
               np.abs((V[T[s]] - V[T[t][0]]) @ normal[t]).max() > eps:
                continue
        joined.append((s, t))
    roots = union_find(len(T), joined)
    _, triangle_region = np.unique(roots, return_inverse=True)
    triangle_region = triangle_region.ravel()

    areas = 0.5 * doubled
    regions: list[Region] = []
    for r in range(triangle_region.max() + 1):
        tris = np.flatnonzero(triangle_region == r)
        w = areas[tris]
        n = (cross[tris]).sum(axis=0)
        n = n / np.linalg.norm(n)
        centres = V[T[tris]].mean(axis=1)
        origin = (centres * w[:, None]).sum(axis=0) / w.sum()
        helper = np.eye(3)[np.argmin(np.abs(n))]
        u = np.cross(helper, n)
        u /= np.linalg.norm(u)
        v = np.cross(n, u)
        regions.append(Region(index=r, material=int(material[tris[0]]), normal=n, origin=origin,
                              axes=np.stack([u, v]), triangles=tris, area=float(w.sum())))

    # boundary half-edges: the twin lies in another region (-1: none, an open sheet's edge)
    twin = np.full(len(half), -1, dtype=np.int64)
    twin[pairs[:, 0]], twin[pairs[:, 1]] = pairs[:, 1], pairs[:, 0]
    half_region = triangle_region[tri_of]
    other = np.where(twin >= 0, half_region[np.maximum(twin, 0)], -1)
    boundary = np.flatnonzero(half_region != other)

    # corners: boundary vertices where the direction or the pair of regions changes
    incident: dict[int, list[int]] = {}
    for h in boundary:
        for vtx in half[h]:
            incident.setdefault(int(vtx), []).append(int(h))
    corner = set()
    for vtx, hs in incident.items():
        # each undirected edge appears as two half-edges (one per region): keep one per edge
        edges = {}
        for h in hs:
            edges.setdefault(tuple(sorted(half[h])), h)
        if len(edges) != 2:
            corner.add(vtx)
            continue
        (e1, h1), (e2, h2) = edges.items()
        pair1 = tuple(sorted((half_region[h1], other[h1])))
        pair2 = tuple(sorted((half_region[h2], other[h2])))
        if pair1 != pair2:
            corner.add(vtx)
            continue
        o1 = e1[0] if e1[1] == vtx else e1[1]
        o2 = e2[0] if e2[1] == vtx else e2[1]
        d1, d2 = V[o1] - V[vtx], V[o2] - V[vtx]
        # collinear and opposite: the vertex lies inside a straight chain
        if np.linalg.norm(np.cross(d1, d2)) > eps * max(np.linalg.norm(d1), np.linalg.norm(d2)) \
                or d1 @ d2 > 0:
            corner.add(vtx)

    # loops of each region, reduced to corners
    chains: dict[tuple[int, int], Chain] = {}
    for region in regions:
        hs = boundary[half_region[boundary] == region.index]
        outgoing: dict[int, list[int]] = {}
        for h in hs:
            outgoing.setdefault(int(half[h, 0]), []).append(int(h))
        used = set()
        for h0 in hs:
            if h0 in used:
                continue
            loop, h = [], int(h0)
            while h not in used:
                used.add(h)
                loop.append(int(half[h, 0]))
                candidates = [g for g in outgoing.get(int(half[h, 1]), []) if g not in used]
                if not candidates:
                    break
                h = candidates[0]
            corners_ = [vtx for vtx in loop if vtx in corner]
            if len(corners_) < 2:
                continue
            region.loops.append(corners_)
            for a, b in zip(corners_, corners_[1:] + corners_[:1]):
                k = (min(a, b), max(a, b))
                if k in chains:
                    chains[k].regions = (chains[k].regions[0], region.index)
                else:
                    chains[k] = Chain(a=k[0], b=k[1], regions=(region.index, -1),
                                      length=float(np.linalg.norm(V[b] - V[a])))
    return regions, chains, triangle_region


def imprint(regions: list, V: np.ndarray, segments: np.ndarray, scale: float) -> None:
    """Give each region the ``segments`` (s, 2, 3) that lie in its plane, strictly inside it.

    A segment that touches a region's boundary is not imprinted (its mesh would need a point
    on the boundary chain); such a sheet edge meets the patches it crosses as it is."""
    from shapely.geometry import LineString, Polygon

    eps = COPLANAR * scale
    for region in regions:
        height = (segments - region.origin) @ region.normal            # (s, 2)
        near = np.flatnonzero(np.abs(height).max(axis=1) <= eps)
        if not len(near):
            continue
        rings = [region.to_2d(V[loop]) for loop in region.loops]
        outer = [r for r in rings if signed_area(r) > 0]
        if len(outer) != 1:
            continue
        holes = [r for r in rings if signed_area(r) < 0]
        inside = Polygon(outer[0], holes).buffer(-1e-6 * scale)
        for k in near:
            uv = region.to_2d(segments[k])
            if inside.contains(LineString(uv)):
                region.imprints.append(uv)
