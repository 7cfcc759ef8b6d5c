"""The patch / element hierarchy of substructuring (Cohen, Greenberg, Immel & Brock 1986).

Coarse *patches* shoot light; fine *elements* receive it. Each patch is the root of a tree
whose nodes split into four children: a quad at its edge midpoints and centre (bilinearly, so
the children are planar quads of the same plane), a triangle at its edge midpoints. The
leaves are the elements. Neighbouring nodes that split share the midpoint of their common
edge; where only one of them splits, its midpoint is a T-vertex on the other's edge (shading
must take care there).

The two sides of a sheet (``Patches.twin``) are split together, so every element of one
side has a twin element on the other.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from ..errors import MeshError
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
        The four nodes each was split into (-1 where it is a leaf).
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

    def subdivide(self, nodes) -> "Hierarchy":
        """Split the given leaf nodes (and their sheet twins) into four children each."""
        nodes = np.unique(np.asarray(nodes, dtype=np.int64))
        if len(nodes) and (nodes.min() < 0 or nodes.max() >= len(self.corners)):
            raise MeshError(f"subdivide: node indices must lie in 0 .. {len(self.corners) - 1}")
        if np.any(self.children[nodes, 0] >= 0):
            raise MeshError("subdivide: some nodes are already split; give leaves "
                            "(hierarchy.leaves)")
        nodes = np.union1d(nodes, _twin_nodes(self, nodes))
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
        for node in nodes:
            c = self.corners[node]
            if c[3] >= 0:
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
            children[node] = np.arange(first, first + 4)
            new_corners.extend(cells)
            new_parent.extend([node] * 4)
            new_patch.extend([self.patch[node]] * 4)
            new_level.extend([self.level[node] + 1] * 4)
        extra = len(new_corners)
        return Hierarchy(self.patches, np.array(vertices, dtype=float),
                         np.concatenate([self.corners, np.array(new_corners, int).reshape(-1, 4)]),
                         np.concatenate([self.parent, np.array(new_parent, int)]),
                         np.concatenate([children, np.full((extra, 4), -1)]),
                         np.concatenate([self.patch, np.array(new_patch, int)]),
                         np.concatenate([self.level, np.array(new_level, int)]))

    def uniform(self, levels: int = 1) -> "Hierarchy":
        """Every leaf split ``levels`` times."""
        tree = self
        for _ in range(levels):
            tree = tree.subdivide(tree.leaves)
        return tree

    def until(self, max_edge: float) -> "Hierarchy":
        """Leaves split until no edge is longer than ``max_edge`` (a uniform mesh of that
        element size; patches already smaller stay whole)."""
        if not max_edge > 0:
            raise MeshError(f"until: max_edge is {max_edge}; give a positive length")
        tree = self
        while True:
            leaves = tree.leaves
            long = leaves[tree.longest_edges()[leaves] > max_edge * (1 + 1e-9)]
            if not len(long):
                return tree
            tree = tree.subdivide(long)

    def longest_edges(self) -> np.ndarray:
        """(N,) float: every node's longest edge."""
        from ..records import corner_edges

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
        owner = np.full(len(finer.corners), -1)
        mine = theirs = np.arange(self.patches.n)
        while len(mine):             # walk both trees down together (children in the same order)
            leaf = self.children[mine, 0] < 0
            owner[theirs[leaf]] = position[mine[leaf]]
            mine, theirs = mine[~leaf], theirs[~leaf]
            if (finer.children[theirs, 0] < 0).any():
                raise MeshError("locate: this hierarchy is split where the finer one is not")
            mine, theirs = self.children[mine].ravel(), finer.children[theirs].ravel()
        for level in range(1, finer.level.max() + 1):   # below a leaf of ours: its owner
            nodes = np.flatnonzero((finer.level == level) & (owner < 0))
            owner[nodes] = owner[finer.parent[nodes]]
        return owner[finer.leaves]

    def node_values(self, element_values: np.ndarray) -> np.ndarray:
        """(N, k): the elements' values (m, k, in ``leaves`` order) and, for every inner node,
        the area-weighted mean of its children's (a patch's radiosity is that of its
        elements)."""
        leaves = self.leaves
        values = np.asarray(element_values, dtype=float)
        if len(values) != len(leaves):
            raise ValueError(f"node_values needs one row per element ({len(leaves)}), got "
                             f"{len(values)}")
        areas = self.areas()
        out = np.zeros((len(self.corners),) + values.shape[1:])
        out[leaves] = values
        for level in range(self.level.max(), 0, -1):
            nodes = np.flatnonzero((self.level == level - 1) & (self.children[:, 0] >= 0))
            kids = self.children[nodes]
            out[nodes] = np.einsum("nk,nk...->n...", areas[kids], out[kids]) / \
                areas[kids].sum(axis=1).reshape((-1,) + (1,) * (values.ndim - 1))
        return out

    def areas(self) -> np.ndarray:
        """(N,) float: every node's area."""
        from ..records import polygon_geometry
        return polygon_geometry(self.vertices, self.corners)[1]


def _share_existing_midpoints(tree: Hierarchy, midpoint: dict) -> None:
    """The midpoints that earlier splits made, by edge: a node split now beside one split
    before uses the same point on their common edge (no crack between them)."""
    for node in np.flatnonzero(tree.children[:, 0] >= 0):
        c = tree.corners[node]
        kids = tree.corners[tree.children[node]]
        if c[3] >= 0:   # the cells subdivide() makes: (a, ab, centre, da), (ab, b, bc, centre) ...
            edges = {(c[0], c[1]): kids[0][1], (c[1], c[2]): kids[1][2],
                     (c[2], c[3]): kids[2][3], (c[3], c[0]): kids[3][0]}
        else:           # (a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)
            edges = {(c[0], c[1]): kids[0][1], (c[1], c[2]): kids[1][2], (c[2], c[0]): kids[0][2]}
        for (a, b), m in edges.items():
            midpoint[(min(a, b), max(a, b))] = int(m)


def _twin_nodes(tree: Hierarchy, nodes: np.ndarray) -> np.ndarray:
    """The leaves on the other side of a sheet that lie under the given ones."""
    p = tree.patches
    nodes = nodes[p.twin[tree.patch[nodes]] >= 0]
    if not len(nodes):
        return np.zeros(0, int)
    leaves = tree.leaves
    others = leaves[p.twin[tree.patch[leaves]] >= 0]
    return others[_match(tree, others, nodes)]


def _twins(tree: Hierarchy, leaves: np.ndarray, sides: np.ndarray) -> np.ndarray:
    """For each leaf leaves[sides] of a sheet, the index (into leaves) of its twin."""
    return sides[_match(tree, leaves[sides], leaves[sides])]


def _match(tree: Hierarchy, pool: np.ndarray, nodes: np.ndarray) -> np.ndarray:
    """For each node, the position in ``pool`` of the node of the twin patch with the same
    centroid (sheets split alike on both sides)."""
    from scipy.spatial import cKDTree

    from ..records import polygon_geometry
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
