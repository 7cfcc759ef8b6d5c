"""The patch / element hierarchy of substructuring (Cohen, Greenberg, Immel & Brock 1986).

Coarse *patches* shoot light; fine *elements* receive it. Each patch is the root of a tree
whose nodes split into four children: a quad at its edge midpoints and centre (bilinearly, so
the children are planar quads of the same plane), a triangle at its edge midpoints. A quad
may instead be halved across one of its two axes, into two children (where the light
changes along one direction only, as across a straight shadow edge, that halves the error
for one element more, not three). The leaves are the elements. Neighbouring nodes that
split share the midpoint of their common edge; where only one of them splits, its midpoint
is a T-vertex on the other's edge (shading must take care there).

The two sides of a sheet (``Patches.twin``) are split together, so every element of one
side has a twin element on the other.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import MeshError
from ..geometry import corner_edges, polygon_geometry
from ..records import Patches


@dataclass(frozen=True)
class Hierarchy:
    """Patches and the tree of elements inside each.

    Attributes
    ----------
    patches : Patches
        The coarse level (the trees' roots; node ``i < patches.n`` is patch ``i``).
    vertices : (v, 3) float
        The patches' vertices, then every split point.
    corners : (N, 4) int
        Every node's corners (into ``vertices``; -1 fourth for triangles), counter-clockwise
        about the patch normal.
    parent : (N,) int
        The node each was split from (-1 for patches).
    children : (N, 4) int
        The nodes each was split into: four, or two then -1 -1 (a quad halved); -1 for all
        where it is a leaf.
    patch : (N,) int
        The patch each node lies in.
    level : (N,) int
        0 for patches, 1 for their first children ...
    """

    patches: Patches
    vertices: np.ndarray
    corners: np.ndarray
    parent: np.ndarray
    children: np.ndarray
    patch: np.ndarray
    level: np.ndarray

    @classmethod
    def of(cls, patches: Patches) -> "Hierarchy":
        """Every patch its own single element."""
        n = patches.n
        return cls(patches, patches.vertices, patches.corners, np.full(n, -1),
                   np.full((n, 4), -1), np.arange(n), np.zeros(n, int))

    @property
    def leaves(self) -> np.ndarray:
        """(m,) int: the nodes that are elements, in node order."""
        return np.flatnonzero(self.children[:, 0] < 0)

    def elements(self) -> Patches:
        """The leaves as Patches: each with its patch's material, region and source face;
        sides of sheets paired (``twin``) as their patches are."""
        leaves = self.leaves
        p = self.patches
        twin = np.full(len(leaves), -1)
        sides = np.flatnonzero(p.twin[self.patch[leaves]] >= 0)
        if len(sides):
            twin[sides] = _twins(self, leaves, sides)
        elements = Patches.from_corners(self.vertices, self.corners[leaves],
                                        p.material[self.patch[leaves]], p.materials,
                                        p.source_face[self.patch[leaves]],
                                        p.region[self.patch[leaves]], name=p.name, twin=twin)
        return dataclasses.replace(elements, camera=p.camera)

    def subdivide(self, nodes, axes=None) -> "Hierarchy":
        """Split the given leaf nodes (and their sheet twins) into four children each, or
        halve quads across one axis.

        Parameters
        ----------
        nodes : (k,) int
            Leaves to split.
        axes : (k,) int, optional
            Per node, -1 for four children (the default, and always for a triangle), 0 to
            halve a quad (a, b, c, d) across its first axis (cutting edges a-b and c-d at
            their midpoints), 1 across its second (edges b-c and d-a); see
            :meth:`axis_lengths`. A sheet's other side is halved across the same line.
        """
        nodes = np.asarray(nodes, dtype=np.int64).ravel()
        axes = np.full(len(nodes), -1) if axes is None else \
            np.asarray(axes, dtype=np.int64).ravel()
        if len(axes) != len(nodes):
            raise MeshError(f"subdivide: {len(axes)} axes for {len(nodes)} nodes; give one "
                            f"per node (-1: four children, 0 or 1: halve a quad)")
        if len(axes) and (axes.min() < -1 or axes.max() > 1):
            raise MeshError("subdivide: an axis must be -1 (four children), 0 or 1 (halve a "
                            "quad across its first or second axis)")
        nodes, first = np.unique(nodes, return_index=True)
        axes = axes[first]
        if len(nodes) and (nodes.min() < 0 or nodes.max() >= len(self.corners)):
            raise MeshError(f"subdivide: node indices must lie in 0 .. {len(self.corners) - 1}")
        if np.any(self.children[nodes, 0] >= 0):
            raise MeshError("subdivide: some nodes are already split; give leaves "
                            "(hierarchy.leaves)")
        axis_of = dict(zip(nodes.tolist(), np.where(self.corners[nodes, 3] >= 0, axes, -1)
                           .tolist()))
        for node, twin in zip(*_twin_pairs(self, nodes)):
            lead, follow = (node, twin) if twin not in axis_of or node < twin else (twin, node)
            axis_of[follow] = self._same_axis(lead, axis_of[lead], follow)
        vertices = list(self.vertices)
        midpoint: dict[tuple[int, int], int] = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in midpoint:
                midpoint[key] = len(vertices)
                vertices.append((vertices[a] + vertices[b]) / 2)
            return midpoint[key]

        _share_existing_midpoints(self, midpoint)
        new_corners, new_parent, new_patch, new_level = [], [], [], []
        children = self.children.copy()
        start = len(self.corners)
        for node in sorted(axis_of):
            c, axis = self.corners[node], axis_of[node]
            if c[3] >= 0 and axis == 0:
                a, b, cc, d = c
                ab, dc = mid(a, b), mid(d, cc)
                cells = [(a, ab, dc, d), (ab, b, cc, dc)]
            elif c[3] >= 0 and axis == 1:
                a, b, cc, d = c
                bc, da = mid(b, cc), mid(d, a)
                cells = [(a, b, bc, da), (da, bc, cc, d)]
            elif c[3] >= 0:
                a, b, cc, d = c
                ab, bc, cd, da = mid(a, b), mid(b, cc), mid(cc, d), mid(d, a)
                centre = len(vertices)
                vertices.append(np.mean([self.vertices[k] for k in c], axis=0))
                cells = [(a, ab, centre, da), (ab, b, bc, centre), (centre, bc, cc, cd),
                         (da, centre, cd, d)]
            else:
                a, b, cc = c[:3]
                ab, bc, ca = mid(a, b), mid(b, cc), mid(cc, a)
                cells = [(a, ab, ca, -1), (ab, b, bc, -1), (ca, bc, cc, -1), (ab, bc, ca, -1)]
            first = start + len(new_corners)
            children[node, :len(cells)] = np.arange(first, first + len(cells))
            new_corners.extend(cells)
            new_parent.extend([node] * len(cells))
            new_patch.extend([self.patch[node]] * len(cells))
            new_level.extend([self.level[node] + 1] * len(cells))
        extra = len(new_corners)
        return Hierarchy(self.patches, np.array(vertices, dtype=float),
                         np.concatenate([self.corners, np.array(new_corners, int).reshape(-1, 4)]),
                         np.concatenate([self.parent, np.array(new_parent, int)]),
                         np.concatenate([children, np.full((extra, 4), -1)]),
                         np.concatenate([self.patch, np.array(new_patch, int)]),
                         np.concatenate([self.level, np.array(new_level, int)]))

    def axis_vectors(self, nodes=None) -> np.ndarray:
        """(k, 2, 3) float: each quad node's two axes, from the middle of edge d-a to that
        of edge b-c, and from the middle of a-b to that of c-d (halving across axis 0 cuts
        it at the first's middle); zeros for triangles. ``nodes`` default all."""
        corners = self.corners if nodes is None else self.corners[np.asarray(nodes)]
        a, b, c, d = (self.vertices[np.maximum(corners[:, k], 0)] for k in range(4))
        quad = (corners[:, 3] >= 0)[:, None, None]
        return np.where(quad, np.stack([(b + c - a - d) / 2, (c + d - a - b) / 2], axis=1),
                        0.0)

    def axis_lengths(self) -> np.ndarray:
        """(N, 2) float: per quad node, a bound on the length of the edges that halving
        across each axis cuts (a-b and c-d for axis 0, b-c and d-a for axis 1): its patch's
        longer such edge times the share of that axis the node spans. Every split keeps
        the patch's axes (the children of a quad are cells of its bilinear grid), so the
        bound halves exactly with each halving, and two meshes that split by it nest (one
        of a smaller size lies inside the other's elements). A triangle's longest edge for
        both (it splits into four only)."""
        p = self.patches
        n = p.n
        a, b, c, d = (p.vertices[np.maximum(p.corners[:, k], 0)] for k in range(4))
        length = lambda x, y: np.linalg.norm(y - x, axis=1)        # noqa: E731
        share = np.ones((len(self.corners), 2))
        share[:n] = np.stack([np.maximum(length(a, b), length(d, c)),
                              np.maximum(length(b, c), length(a, d))], axis=1)
        split = self.children[:, 0] >= 0
        halved = split & (self.children[:, 2] < 0)
        # which axis a halved node was cut across: its first child keeps corner b on axis 1
        first = self.corners[np.maximum(self.children[:, 0], 0), 1]
        cut = np.where(first == self.corners[:, 1], 1, 0)
        for level in range(1, self.level.max() + 1 if len(self.level) else 0):
            nodes = np.flatnonzero(self.level == level)
            parent = self.parent[nodes]
            half = np.full((len(nodes), 2), 0.5)
            keep = halved[parent]
            half[keep, 1 - cut[parent[keep]]] = 1.0
            share[nodes] = share[parent] * half
        return np.where((self.corners[:, 3] >= 0)[:, None], share,
                        self.longest_edges()[:, None])

    def _same_axis(self, lead: int, axis: int, follow: int) -> int:
        """The axis of node ``follow`` (a sheet's other side) along ``lead``'s ``axis``."""
        if axis < 0 or self.corners[follow, 3] < 0:
            return -1
        along = self.axis_vectors([lead])[0, axis]
        return int(np.argmax(np.abs(self.axis_vectors([follow])[0] @ along)))

    def uniform(self, levels: int = 1) -> "Hierarchy":
        """Every leaf split ``levels`` times."""
        tree = self
        for _ in range(levels):
            tree = tree.subdivide(tree.leaves)
        return tree

    def until(self, max_edge: float) -> "Hierarchy":
        """Leaves split until no edge is longer than ``max_edge``: a uniform mesh of that
        element size. A quad with both axes too long splits into four, one with only one
        into two across it (a long thin patch becomes a row of elements, not slivers); a
        triangle into four; patches already smaller stay whole."""
        if not max_edge > 0:
            raise MeshError(f"until: max_edge is {max_edge}; give a positive length")
        tree = self
        while True:
            leaves = tree.leaves
            long = tree.axis_lengths()[leaves] > max_edge * (1 + 1e-9)          # (m, 2)
            split = long.any(axis=1)
            if not split.any():
                return tree
            axes = np.where(long.all(axis=1) | (tree.corners[leaves, 3] < 0), -1,
                            np.argmax(long, axis=1))
            tree = tree.subdivide(leaves[split], axes[split])

    def depths(self) -> np.ndarray:
        """(N,) float: every node's depth in four-way splits (0 for patches; a halving
        counts one half)."""
        depth = np.zeros(len(self.corners))
        halved = self.children[:, 2] < 0
        for level in range(1, self.level.max() + 1 if len(self.level) else 0):
            nodes = np.flatnonzero(self.level == level)
            parent = self.parent[nodes]
            depth[nodes] = depth[parent] + np.where(halved[parent], 0.5, 1.0)
        return depth

    def longest_edges(self) -> np.ndarray:
        """(N,) float: every node's longest edge."""
        ends = self.vertices[np.maximum(corner_edges(self.corners), 0)]      # (N, 4, 2, 3)
        lengths = np.linalg.norm(ends[:, :, 1] - ends[:, :, 0], axis=2)
        return np.where(self.corners >= 0, lengths, 0.0).max(axis=1)

    def locate(self, finer: "Hierarchy") -> np.ndarray:
        """(m',) int: for each leaf of ``finer`` (a hierarchy of the same patches split at
        least wherever this one is, such as a finer uniform mesh), the position in
        ``self.leaves`` of the element that contains it."""
        if finer.patches is not self.patches:
            raise MeshError("locate: the two hierarchies must be built on the same patches")
        position = np.full(len(self.corners), -1)
        position[self.leaves] = np.arange(len(self.leaves))
        leaves = finer.leaves
        points = polygon_geometry(finer.vertices, finer.corners[leaves])[2]
        normals = self.patches.normals[finer.patch[leaves]]
        node = finer.patch[leaves].copy()
        while True:                  # down our tree, into the child that holds the centroid
            inner = np.flatnonzero(self.children[node, 0] >= 0)
            if not len(inner):
                break
            kids = self.children[node[inner]]                               # (q, 4)
            inside = np.stack([np.where(kids[:, k] >= 0, self._inside(
                np.maximum(kids[:, k], 0), points[inner], normals[inner]), -np.inf)
                for k in range(4)], axis=1)
            node[inner] = kids[np.arange(len(inner)), inside.argmax(axis=1)]
        # each finer leaf lies wholly in the element found (its corners, to rounding)
        corners = finer.vertices[np.maximum(finer.corners[leaves], 0)]      # (m', 4, 3)
        size = finer.longest_edges()[leaves]
        worst = np.min([np.where(finer.corners[leaves, k] >= 0, self._inside(
            node, corners[:, k], normals), np.inf) for k in range(4)], axis=0)
        if np.any(worst < -1e-6 * size):
            raise MeshError("locate: this hierarchy is split where the finer one is not")
        return position[node]

    def _inside(self, nodes, points, normals) -> np.ndarray:
        """(p,) float: how far inside node ``nodes[i]``'s polygon ``points[i]`` lies (its
        least distance to an edge's line, in the plane; negative outside)."""
        ends = self.vertices[np.maximum(corner_edges(self.corners[nodes]), 0)]  # (p, 4, 2, 3)
        edge = ends[:, :, 1] - ends[:, :, 0]
        side = np.einsum("pkx,px->pk", np.cross(edge, points[:, None] - ends[:, :, 0]),
                         normals) / np.maximum(np.linalg.norm(edge, axis=2), 1e-300)
        return np.where(self.corners[nodes] >= 0, side, np.inf).min(axis=1)

    def node_values(self, element_values: np.ndarray) -> np.ndarray:
        """(N, k): the elements' values (m, k, in ``leaves`` order) and, for every inner node,
        the area-weighted mean of its children's (a patch's radiosity is that of its
        elements)."""
        leaves = self.leaves
        values = np.asarray(element_values, dtype=float)
        if len(values) != len(leaves):
            raise MeshError(f"node_values needs one row per element ({len(leaves)}), got "
                            f"{len(values)}")
        areas = self.areas()
        out = np.zeros((len(self.corners),) + values.shape[1:])
        out[leaves] = values
        for level in range(self.level.max(), 0, -1):
            nodes = np.flatnonzero((self.level == level - 1) & (self.children[:, 0] >= 0))
            kids = self.children[nodes]
            weights = np.where(kids >= 0, areas[np.maximum(kids, 0)], 0.0)    # two or four
            out[nodes] = np.einsum("nk,nk...->n...", weights, out[np.maximum(kids, 0)]) / \
                weights.sum(axis=1).reshape((-1,) + (1,) * (values.ndim - 1))
        return out

    def areas(self) -> np.ndarray:
        """(N,) float: every node's area."""
        return polygon_geometry(self.vertices, self.corners)[1]


def _share_existing_midpoints(tree: Hierarchy, midpoint: dict) -> None:
    """The midpoints that earlier splits made, by edge: a node split now beside one split
    before uses the same point on their common edge (no crack between them)."""
    for node in np.flatnonzero(tree.children[:, 0] >= 0):
        c = tree.corners[node]
        kids = tree.corners[tree.children[node][tree.children[node] >= 0]]
        if c[3] >= 0 and len(kids) == 2 and kids[0][1] == c[1]:   # halved: (a, b, bc, da) ...
            edges = {(c[1], c[2]): kids[0][2], (c[3], c[0]): kids[0][3]}
        elif c[3] >= 0 and len(kids) == 2:                         # (a, ab, dc, d) ...
            edges = {(c[0], c[1]): kids[0][1], (c[2], c[3]): kids[0][2]}
        elif c[3] >= 0:  # the cells subdivide() makes: (a, ab, centre, da), (ab, b, bc, ..) ..
            edges = {(c[0], c[1]): kids[0][1], (c[1], c[2]): kids[1][2],
                     (c[2], c[3]): kids[2][3], (c[3], c[0]): kids[3][0]}
        else:            # (a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)
            edges = {(c[0], c[1]): kids[0][1], (c[1], c[2]): kids[1][2], (c[2], c[0]): kids[0][2]}
        for (a, b), m in edges.items():
            midpoint[(min(a, b), max(a, b))] = int(m)


def _twin_pairs(tree: Hierarchy, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The given nodes that lie on a sheet, and for each the leaf on its other side that
    lies under it: two (k,) int arrays."""
    p = tree.patches
    nodes = nodes[p.twin[tree.patch[nodes]] >= 0]
    if not len(nodes):
        return nodes, np.zeros(0, int)
    leaves = tree.leaves
    others = leaves[p.twin[tree.patch[leaves]] >= 0]
    return nodes, others[_match(tree, others, nodes)]


def _twins(tree: Hierarchy, leaves: np.ndarray, sides: np.ndarray) -> np.ndarray:
    """For each leaf leaves[sides] of a sheet, the index (into leaves) of its twin."""
    return sides[_match(tree, leaves[sides], leaves[sides])]


def _match(tree: Hierarchy, pool: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """For each node, the position in ``pool`` of the node of the twin patch with the same
    centroid (sheets split alike on both sides)."""
    from scipy.spatial import cKDTree
    centroids = polygon_geometry(tree.vertices, tree.corners)[2]
    p = tree.patches
    want = p.twin[tree.patch[nodes]]
    found = cKDTree(centroids[pool]).query(centroids[nodes], k=min(8, len(pool)))[1]
    found = found.reshape(len(nodes), -1)
    out = np.empty(len(nodes), int)
    for k, candidates in enumerate(found):
        ok = [c for c in np.atleast_1d(candidates) if tree.patch[pool[c]] == want[k]]
        if not ok:
            raise MeshError("a sheet's two sides were split differently; split both together")
        out[k] = ok[0]
    return out
