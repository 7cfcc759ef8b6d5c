"""``make_patches``: mesh every planar region of a scene into well-shaped patches.

1. The region boundaries are cut into straight chains shared by two regions
   (:mod:`prosim.patches.regions`); each chain is subdivided once, and both regions use the
   same points, so the patch mesh is conforming (neighbours share vertices) and closed.
2. A region that is a convex quadrilateral whose opposite sides carry matching points is
   meshed as a structured grid of quads (bilinear). Any other region is triangulated with
   Shewchuk's Triangle under a minimum-angle and maximum-area constraint, and pairs of
   triangles that make a well-shaped convex quad are merged.
3. Triangle may split boundary segments to meet the angle bound; the new points are added to
   the chain, and the region on the other side is meshed again, until nothing changes.

Between 1 and 2, the patches every region will get are estimated from the chains' pieces
(:mod:`prosim.patches.budget`), and a mesh of more than ``MAX_PATCHES`` is refused with the
feature to blame and what would fit.
"""
from __future__ import annotations

import dataclasses
from numbers import Real

import numpy as np

from ..errors import MeshError
from ..geometry import merge_close_points
from ..polygons import point_inside, signed_area
from ..quick import quick
from ..records import Patches, Scene
from .budget import MAX_PATCHES, MeshPlan, quad_sides
from .regions import Chain, Region, find_regions, imprint

MAX_ROUNDS = 8
QUAD_MAX_ASPECT = 4.0
MERGE_MAX_ASPECT = 2.5      # triangle pairs merge only into quads this regular
MERGE_MAX_ANGLE_DEV = 45.0  # degrees from 90 at every corner of a merged quad


def default_max_edge(scene: Scene) -> float:
    """A twelfth of the scene's largest dimension (a sixth with PROSIM_QUICK=1)."""
    size = float(np.ptp(scene.vertices, axis=0).max())
    return size / (6 if quick() else 12)


def make_patches(scene: Scene, max_edge: float | None = None, min_angle: float = 20.0,
                 quads: bool = True) -> Patches:
    """Mesh a scene's planar regions into triangle and quad patches.

    Parameters
    ----------
    scene : Scene
    max_edge : float, optional
        Target patch edge length in scene units (default :func:`default_max_edge`).
    min_angle : float
        Smallest triangle angle in degrees Triangle must reach (where the region's own
        corners allow); at most 33.
    quads : bool
        Make quads where the region allows (structured grids, merged triangle pairs).

    Returns
    -------
    Patches
        Closed and conforming: every patch edge is shared by exactly two patches. The sides
        of thin sheets (``scene.triangle_sheet``) come last: all front sides, then all back
        sides in the same order, paired by ``twin``.

    Raises
    ------
    MeshError
        For a ``max_edge`` or ``min_angle`` that is not a number in range, a scene whose
        vertices are not finite, and, before any region is meshed, a mesh that would have more
        than MAX_PATCHES patches (thin features, too small a ``max_edge``): the message names
        the face, its solid and material, and the thickness or ``max_edge`` that would fit.
    """
    bad = int((~np.isfinite(scene.vertices)).any(axis=1).sum())
    if bad:
        raise MeshError(f"scene {scene.name!r} has {bad} vertices that are not finite (nan or "
                        "inf); build it with load_scene or Environment.build, which refuse such "
                        "geometry")
    if max_edge is None:
        max_edge = default_max_edge(scene)
    max_edge = _number(max_edge, "max_edge", "a positive patch size in scene units, e.g. 0.25")
    min_angle = _number(min_angle, "min_angle", "an angle in degrees in (0, 33], e.g. 20")
    if not (np.isfinite(max_edge) and max_edge > 0):
        raise MeshError(f"max_edge is {max_edge}; give a positive patch size in scene units")
    if not 0 < min_angle <= 33:
        raise MeshError(f"min_angle is {min_angle}; give an angle in (0, 33] degrees (Triangle "
                        "guarantees at most 33)")
    size = float(np.ptp(scene.vertices, axis=0).max())
    if max_edge < size * 1e-4:
        raise MeshError(f"max_edge {max_edge} is {size / max_edge:.0f} times smaller than the "
                        f"scene ({size:.3g} across); that would make billions of patches")
    sheets = _part(scene, scene.triangle_sheet) if scene.triangle_sheet.any() else None
    air = _mesh_surface(_part(scene, ~scene.triangle_sheet), max_edge, min_angle, quads,
                        imprints=None if sheets is None else _open_edges(sheets))
    air.check_closed()
    patches = air if sheets is None else _with_sheets(air, _mesh_surface(
        sheets, max_edge, min_angle, quads, budget=MAX_PATCHES - air.n, sides=2))
    return dataclasses.replace(patches, camera=scene.camera)


def _mesh_surface(scene: Scene, max_edge, min_angle, quads, imprints=None, budget=None,
                  sides=1) -> Patches:
    """Mesh one surface (the air's closed boundary, or the sheets) region by region;
    ``imprints`` (s, 2, 3): segments the patch edges must follow where they lie inside a region.
    Refuses to make more than ``budget`` (default MAX_PATCHES) patches, counting each
    ``sides`` times (2 for sheets)."""
    regions, chains, _ = find_regions(scene)
    V = scene.vertices
    if imprints is not None:
        imprint(regions, V, imprints, float(np.ptp(V, axis=0).max()))
    _initial_subdivision(scene, regions, chains, V, max_edge, quads,
                         MAX_PATCHES if budget is None else budget, sides)

    meshes: dict[int, tuple] = {}
    dirty = set(range(len(regions)))
    for round_ in range(MAX_ROUNDS + 1):
        if not dirty:
            break
        final = round_ == MAX_ROUNDS
        changed: set[tuple[int, int]] = set()
        for r in sorted(dirty):
            meshes[r], requests = _mesh_region(regions[r], chains, V, max_edge, min_angle, quads,
                                               allow_boundary_points=not final)
            for key, params in requests.items():
                if _add_params(chains[key], params):
                    changed.add(key)
        dirty = {r for key in changed for r in chains[key].regions if r >= 0}

    return _assemble(scene, regions, chains, meshes)


def _number(value, name: str, hint: str) -> float:
    """``value`` as a float, or MeshError if it is not a real number (a string, a bool, None)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, Real):
        raise MeshError(f"{name} is {value!r} (a {type(value).__name__}); give {hint}")
    return float(value)


def _open_edges(scene: Scene) -> np.ndarray:
    """(s, 2, 3) float: the edges of the scene's triangles that only one triangle has."""
    T = scene.triangles
    edges = np.sort(np.concatenate([T[:, [0, 1]], T[:, [1, 2]], T[:, [2, 0]]]), axis=1)
    unique, counts = np.unique(edges, axis=0, return_counts=True)
    return scene.vertices[unique[counts == 1]]


def _part(scene: Scene, keep: np.ndarray) -> Scene:
    """The scene's triangles where ``keep``, with only the vertices they use."""
    used, inverse = np.unique(scene.triangles[keep], return_inverse=True)
    return dataclasses.replace(scene, vertices=scene.vertices[used],
                               triangles=inverse.reshape(-1, 3),
                               triangle_material=scene.triangle_material[keep],
                               triangle_face=scene.triangle_face[keep],
                               triangle_sheet=scene.triangle_sheet[keep])


def _with_sheets(air: Patches, front: Patches) -> Patches:
    """The air's patches, then the sheets' front sides, then their back sides: the same
    polygons on their own vertices (so each side is shaded on its own), turned the other way."""
    n, m, v = air.n, front.n, len(front.vertices)
    offset = len(air.vertices)
    front_corners = np.where(front.corners >= 0, front.corners + offset, -1)
    back_corners = np.where(front.corners >= 0, front.corners + offset + v, -1)
    # reversed: corners (a, b, c, d) -> (a, d, c, b); a triangle's (a, b, c) -> (a, c, b)
    quad = front.is_quad
    back_corners = np.where(quad[:, None], back_corners[:, [0, 3, 2, 1]],
                            np.column_stack([back_corners[:, [0, 2, 1]], np.full(m, -1)]))
    regions = air.region.max() + 1
    return Patches.from_corners(
        np.concatenate([air.vertices, front.vertices, front.vertices]),
        np.concatenate([air.corners, front_corners, back_corners]),
        np.concatenate([air.material, front.material, front.material]), air.materials,
        source_face=np.concatenate([air.source_face, front.source_face, front.source_face]),
        region=np.concatenate([air.region, front.region + regions,
                               front.region + regions + front.region.max() + 1]),
        name=air.name,
        twin=np.concatenate([np.full(n, -1), np.arange(m) + n + m, np.arange(m) + n]))


# ---- chain subdivision ---------------------------------------------------------------------

def _initial_subdivision(scene, regions, chains, V, max_edge, quads, budget, sides=1):
    """Uniform points on every chain; chains along thin strips get shorter pieces.

    Raises MeshError, before anything is meshed, if the regions would get more than
    ``budget`` patches (each counted ``sides`` times) or a chain more than MAX_CHAIN_PIECES
    pieces."""
    plan = MeshPlan(scene, regions, chains, V, quads, sides)
    pieces = plan.pieces(max_edge)
    plan.check(pieces, max_edge, budget)
    for key, n in zip(plan.keys, pieces.astype(np.int64)):
        chains[key].params = np.arange(1, n) / n


def _add_params(chain: Chain, params) -> bool:
    """Merge new subdivision points into a chain; True if any was new."""
    tol = 1e-9
    new = [t for t in params if tol < t < 1 - tol and
           (chain.params.size == 0 or np.abs(chain.params - t).min() > 1e-7)]
    if not new:
        return False
    chain.params = np.unique(np.concatenate([chain.params, new]))
    return True


def _chain_points(chain: Chain, start: int):
    """Interior points of a chain walked from corner ``start``: list of (key, param)."""
    key = (chain.a, chain.b)
    params = chain.params if start == chain.a else chain.params[::-1]
    return [(key, float(t)) for t in params]


def _loop_points(region: Region, chains, loop):
    """The boundary points of one loop: (point keys, 3D positions)."""
    keys = []
    for a, b in zip(loop, loop[1:] + loop[:1]):
        keys.append(("v", a))
        chain = chains[(min(a, b), max(a, b))]
        keys.extend(("c", k, t) for k, t in _chain_points(chain, a))
    return keys


def _position(key, chains, V):
    if key[0] == "v":
        return V[key[1]]
    chain = chains[key[1]]
    return V[chain.a] + key[2] * (V[chain.b] - V[chain.a])


# ---- meshing one region --------------------------------------------------------------------

def _mesh_region(region, chains, V, max_edge, min_angle, quads, allow_boundary_points):
    """Mesh one region. Returns ((point keys, uv, cells), requests) where cells is
    (c, 4) int into the local points (-1 for triangles), and requests maps chain keys to
    new parameters the region wants on them."""
    if quads and not region.imprints:
        grid = _structured(region, chains, V)
        if grid is not None:
            return grid
    return _triangulate(region, chains, V, max_edge, min_angle, quads, allow_boundary_points)


def _side_params(side, chains, V):
    """Normalised arc-length positions of the interior points of one side, and their keys."""
    keys, positions = [], []
    total = sum(chains[k].length for k, _ in side)
    run = 0.0
    for j, (key, start) in enumerate(side):
        chain = chains[key]
        if j > 0:
            keys.append(("v", start))
            positions.append(run / total)
        for _, t in _chain_points(chain, start):
            keys.append(("c", key, t))
            s = t if start == chain.a else 1 - t
            positions.append((run + s * chain.length) / total)
        run += chain.length
    return keys, np.array(positions)


def _structured(region, chains, V):
    sides = quad_sides(region, chains, V)
    if sides is None:
        return None
    data = [_side_params(side, chains, V) for side in sides]
    s0, s2 = data[0][1], 1 - data[2][1][::-1]
    s1, s3 = data[1][1], 1 - data[3][1][::-1]
    if len(s0) != len(s2) or len(s1) != len(s3) or \
            (len(s0) and np.abs(s0 - s2).max() > 1e-6) or \
            (len(s1) and np.abs(s1 - s3).max() > 1e-6):
        return None
    su = np.concatenate([[0.0], s0, [1.0]])
    sv = np.concatenate([[0.0], s1, [1.0]])
    corners = [side[0][1] for side in sides]
    c = region.to_2d(V[corners])
    nu, nv = len(su), len(sv)
    U, W = np.meshgrid(su, sv, indexing="ij")
    uv = ((1 - U) * (1 - W))[..., None] * c[0] + (U * (1 - W))[..., None] * c[1] + \
         (U * W)[..., None] * c[2] + ((1 - U) * W)[..., None] * c[3]
    keys = np.empty((nu, nv), dtype=object)
    for i in range(nu):
        for j in range(nv):
            keys[i, j] = ("r", region.index, i, j)
    keys[0, 0], keys[-1, 0], keys[-1, -1], keys[0, -1] = [("v", k) for k in corners]
    keys[1:-1, 0] = data[0][0]
    keys[-1, 1:-1] = data[1][0]
    keys[1:-1, -1] = data[2][0][::-1]
    keys[0, 1:-1] = data[3][0][::-1]
    index = np.arange(nu * nv).reshape(nu, nv)
    cells = np.stack([index[:-1, :-1], index[1:, :-1], index[1:, 1:], index[:-1, 1:]],
                     axis=-1).reshape(-1, 4)
    flat_uv = uv.reshape(-1, 2)
    # boundary points keep their exact chain positions
    for i in range(nu):
        for j in range(nv):
            if keys[i, j][0] != "r":
                flat_uv[index[i, j]] = region.to_2d(_position(keys[i, j], chains, V)[None])[0]
    if _quad_aspect(flat_uv[cells]).max() > QUAD_MAX_ASPECT:
        return None
    return (list(keys.ravel()), flat_uv, cells), {}


def _triangulate(region, chains, V, max_edge, min_angle, quads, allow_boundary_points):
    import triangle as tr

    keys, segments, markers, holes = [], [], [], []
    marker_chain = {}
    for loop in region.loops:
        loop_keys = _loop_points(region, chains, loop)
        start = len(keys)
        keys.extend(loop_keys)
        m = len(loop_keys)
        for i in range(m):
            segments.append((start + i, start + (i + 1) % m))
        # marker per segment = its chain
        i = 0
        for a, b in zip(loop, loop[1:] + loop[:1]):
            key = (min(a, b), max(a, b))
            code = marker_chain.setdefault(key, len(marker_chain) + 2)
            for _ in range(len(chains[key].params) + 1):
                markers.append(code)
                i += 1
    points = np.array([_position(k, chains, V) for k in keys])
    uv = region.to_2d(points)
    # imprinted segments, cut to max_edge; Triangle keeps them as edges (marker 1: interior)
    if region.imprints:
        cut = [a + (b - a) * np.linspace(
            0, 1, max(1, int(np.ceil(np.linalg.norm(b - a) / max_edge))) + 1)[:, None]
            for a, b in region.imprints]
        extra, inverse = merge_close_points(
            np.column_stack([np.concatenate(cut), np.zeros(sum(map(len, cut)))]))
        ends = np.cumsum([0] + [len(c) for c in cut])
        for start, stop in zip(ends[:-1], ends[1:]):
            segments.extend(zip(len(uv) + inverse[start:stop - 1],
                                len(uv) + inverse[start + 1:stop]))
            markers.extend([1] * (stop - start - 1))
        keys.extend(("i", region.index, k) for k in range(len(extra)))
        uv = np.concatenate([uv, extra[:, :2]])
    for loop in region.loops:
        ring = region.to_2d(V[loop])
        if signed_area(ring) < 0:  # a hole: Triangle needs a point inside it
            holes.append(point_inside(region.to_2d(
                np.array([_position(k, chains, V) for k in _loop_points(region, chains, loop)]))))
    area = 0.45 * max_edge ** 2
    # Triangle cannot beat a corner of the region sharper than min_angle; asking it to only
    # makes a cascade of tiny triangles there (facets and boolean cuts of curved surfaces),
    # so such regions get the area constraint alone.
    sharp = _min_corner_angle(region, V) < min_angle
    quality = "" if sharp else f"q{min_angle:.6g}"
    # positional: Triangle reads the area's digits and stops at an exponent ("6e-05" would be
    # taken as 6, and no area bound at all below 1e-4)
    opts = f"p{quality}a{np.format_float_positional(area, trim='-')}Q" + \
        ("" if allow_boundary_points and not sharp else "Y")
    data = {"vertices": uv, "segments": np.array(segments),
            "segment_markers": np.array(markers)[:, None]}
    if holes:
        data["holes"] = np.array(holes)
    out = tr.triangulate(data, opts)
    new_uv = out["vertices"]
    triangles = out["triangles"]
    vm = out["vertex_markers"].ravel()
    code_chain = {code: key for key, code in marker_chain.items()}
    requests: dict = {}
    all_keys = list(keys)
    for i in range(len(uv), len(new_uv)):
        if vm[i] >= 2:  # a new point on a boundary chain
            key = code_chain[int(vm[i])]
            chain = chains[key]
            a2, b2 = region.to_2d(V[[chain.a, chain.b]])
            d = b2 - a2
            t = float(np.clip((new_uv[i] - a2) @ d / (d @ d), 0, 1))
            requests.setdefault(key, []).append(t)
            all_keys.append(("c", key, t))
        else:
            all_keys.append(("t", region.index, i))
    # Triangle returns counter-clockwise triangles in the (u, v) plane, i.e. around the normal
    tri_uv = new_uv[triangles]
    flip = _signed_area_many(tri_uv) < 0
    triangles[flip] = triangles[flip][:, ::-1]
    imprinted = out["segments"][out["segment_markers"].ravel() == 1]
    cells = _merge_quads(new_uv, triangles, map(tuple, np.sort(imprinted, axis=1))) if quads else \
        np.concatenate([triangles, -np.ones((len(triangles), 1), int)], axis=1)
    return (all_keys, new_uv, cells), requests


def _min_corner_angle(region: Region, V) -> float:
    """Smallest interior angle (degrees) at the corners of a region's loops."""
    smallest = 180.0
    for loop in region.loops:
        ring = region.to_2d(V[loop])
        prev = np.roll(ring, 1, axis=0) - ring
        nxt = np.roll(ring, -1, axis=0) - ring
        cos = np.einsum("ij,ij->i", prev, nxt) / (np.linalg.norm(prev, axis=1) *
                                                  np.linalg.norm(nxt, axis=1))
        angle = np.degrees(np.arccos(np.clip(cos, -1, 1)))
        smallest = min(smallest, float(angle.min()))
    return smallest


def _signed_area_many(tris):
    a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) -
                  (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def _quad_aspect(quads_uv):
    """(q,) longest over shortest edge of quads given as (q, 4, 2)."""
    edges = np.linalg.norm(np.roll(quads_uv, -1, axis=1) - quads_uv, axis=2)
    return edges.max(axis=1) / edges.min(axis=1)


def _quad_angles(quads_uv):
    """(q, 4) interior angles in degrees, and (q,) whether the quad is strictly convex."""
    prev = np.roll(quads_uv, 1, axis=1) - quads_uv
    nxt = np.roll(quads_uv, -1, axis=1) - quads_uv
    cos = np.einsum("qij,qij->qi", prev, nxt) / (
        np.linalg.norm(prev, axis=2) * np.linalg.norm(nxt, axis=2))
    cross = nxt[..., 0] * prev[..., 1] - nxt[..., 1] * prev[..., 0]
    return np.degrees(np.arccos(np.clip(cos, -1, 1))), np.all(cross > 0, axis=1)


def _merge_quads(uv, triangles, keep=()):
    """Greedily merge pairs of triangles sharing an edge into regular convex quads; the
    edges in ``keep`` ((min, max) point pairs: imprinted segments) stay edges."""
    n = len(triangles)
    keep = set(keep)
    edge_tri: dict = {}
    for t, (a, b, c) in enumerate(triangles):
        for e0, e1, opp in ((a, b, c), (b, c, a), (c, a, b)):
            edge_tri.setdefault((min(e0, e1), max(e0, e1)), []).append((t, e0, e1, opp))
    candidates, quads_list = [], []
    for (p, q), users in edge_tri.items():
        if len(users) != 2 or (p, q) in keep:
            continue
        (t1, a, b, c), (t2, _, _, d) = users
        quad = [c, a, d, b]  # triangle t1 is (a, b, c) ccw: c-a-d-b goes around ccw
        candidates.append((t1, t2))
        quads_list.append(quad)
    if not candidates:
        return np.concatenate([triangles, -np.ones((n, 1), int)], axis=1)
    quads_arr = np.array(quads_list)
    quv = uv[quads_arr]
    angles, convex = _quad_angles(quv)
    aspect = _quad_aspect(quv)
    deviation = np.abs(angles - 90).max(axis=1)
    ok = convex & (aspect <= MERGE_MAX_ASPECT) & (deviation <= MERGE_MAX_ANGLE_DEV)
    used = np.zeros(n, bool)
    cells = []
    for k in np.flatnonzero(ok)[np.argsort(deviation[ok] + 10 * (aspect[ok] - 1), kind="stable")]:
        t1, t2 = candidates[k]
        if used[t1] or used[t2]:
            continue
        used[t1] = used[t2] = True
        cells.append(quads_arr[k])
    for t in np.flatnonzero(~used):
        cells.append(list(triangles[t]) + [-1])
    return np.array(cells, dtype=np.int64)


# ---- assembly ------------------------------------------------------------------------------

def _assemble(scene: Scene, regions, chains, meshes) -> Patches:
    V = scene.vertices
    global_id: dict = {}
    positions: list = []
    corners_all, material, region_of, faces = [], [], [], []
    for r, (keys, uv, cells) in sorted(meshes.items()):
        region = regions[r]
        local = np.empty(len(keys), dtype=np.int64)
        for i, key in enumerate(keys):
            if key[0] in ("v", "c"):
                gid = global_id.get(key)
                if gid is None:
                    gid = global_id[key] = len(positions)
                    positions.append(_position(key, chains, V))
            else:
                gid = len(positions)
                positions.append(region.to_3d(uv[i]))
            local[i] = gid
        cells = np.asarray(cells)
        corners = np.where(cells >= 0, local[np.maximum(cells, 0)], -1)
        corners_all.append(corners)
        material.append(np.full(len(cells), region.material))
        region_of.append(np.full(len(cells), r))
        faces.append(_source_faces(scene, region, uv, cells))
    vertices = np.array(positions)
    corners = np.concatenate(corners_all)
    patches = Patches.from_corners(vertices, corners, np.concatenate(material), scene.materials,
                                   source_face=np.concatenate(faces),
                                   region=np.concatenate(region_of), name=scene.name)
    return patches


def _source_faces(scene: Scene, region: Region, uv, cells) -> np.ndarray:
    """(c,) int: the B-rep face under each cell's centre."""
    faces = scene.triangle_face[region.triangles]
    if np.all(faces == faces[0]):
        return np.full(len(cells), faces[0])
    centre = np.array([uv[c[c >= 0]].mean(axis=0) for c in cells])
    corners = scene.vertices[scene.triangles[region.triangles]].reshape(-1, 3)
    tri = region.to_2d(corners).reshape(-1, 3, 2)
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    # barycentric coordinates of every centre in every triangle: (cells, triangles)
    v0, v1 = b - a, c - a
    v2 = centre[:, None, :] - a[None]
    d00 = np.einsum("ij,ij->i", v0, v0)
    d01 = np.einsum("ij,ij->i", v0, v1)
    d11 = np.einsum("ij,ij->i", v1, v1)
    d20 = np.einsum("kij,ij->ki", v2, v0)
    d21 = np.einsum("kij,ij->ki", v2, v1)
    denom = np.where(d00 * d11 - d01 ** 2 != 0, d00 * d11 - d01 ** 2, 1.0)
    beta = (d11 * d20 - d01 * d21) / denom
    gamma = (d00 * d21 - d01 * d20) / denom
    inside = np.minimum(np.minimum(beta, gamma), 1 - beta - gamma)
    return faces[np.argmax(inside, axis=1)]
