"""Ray casting against the patches, shared by the methods that see occlusion (Embree).

Rays are batched through trimesh's Embree intersector (embreex): millions per second, the
first hit of each ray, reported as a patch index. Embree works in single precision, so rays
start a small distance off their patch (``offset``), and the scene is moved to be centred on
the origin first: a room a million units from the origin would otherwise have float32 steps
of 0.06 and every ray would start inside its own patch.
"""
from __future__ import annotations

import numpy as np

from ..records import Patches
from .base import cached_on


class Visibility:
    """First-hit queries against a set of patches.

    Parameters
    ----------
    patches : Patches
    """

    def __init__(self, patches: Patches):
        from embreex import rtcore_scene
        from embreex.mesh_construction import TriangleMesh
        from trimesh.ray.ray_pyembree import RayMeshIntersector

        mesh = patches.to_trimesh()
        self.centre = (patches.vertices.min(axis=0) + patches.vertices.max(axis=0)) / 2
        mesh.apply_translation(-self.centre)
        self.patch_of_triangle = np.asarray(mesh.metadata["patch"])
        self.intersector = RayMeshIntersector(mesh)
        # shadow rays ask Embree's occlusion query directly (any hit before the segment's
        # end): trimesh's intersector has none, and finding each first hit and its location
        # to compare distances cost three times as long
        self._occluders = rtcore_scene.EmbreeScene()
        TriangleMesh(scene=self._occluders, vertices=mesh.vertices.astype(np.float32),
                     indices=mesh.faces.astype(np.int32))
        self.scale = float(np.ptp(patches.vertices, axis=0).max())
        self.offset = 1e-6 * self.scale
        self.normals = patches.normals
        self.twin = patches.twin
        self.rays = 0

    @classmethod
    def of(cls, patches: Patches) -> "Visibility":
        """The (cached) intersector for ``patches``: building it costs a BVH."""
        return cached_on(patches, "visibility", cls)

    def first_patch(self, origins: np.ndarray, directions: np.ndarray,
                    through_back_faces: bool = False) -> np.ndarray:
        """(r,) int: the patch each ray hits first, -1 where it escapes or meets a patch
        from behind.

        Parameters
        ----------
        origins, directions : (r, 3) float
        through_back_faces : bool
            Pass through patches met from behind: for rays that start inside a solid wall
            (from the back of a transmitting patch), what they see is the first surface that
            faces them beyond it.
        """
        self.rays += len(origins)
        origins = origins - self.centre
        tri = self.intersector.intersects_first(np.ascontiguousarray(origins),
                                                np.ascontiguousarray(directions))
        patch = np.where(tri >= 0, self.patch_of_triangle[np.maximum(tri, 0)], -1)
        patch = self._facing_side(directions, patch)
        if through_back_faces:
            return self._past_back_faces(origins, directions, patch)
        # a ray that meets a patch from behind is stopped there, but reaches no patch: its
        # light is not what that patch receives (it has no front that way), as the exact
        # factor's cos < 0 says. Through an edge where a front meets a back, Embree reports
        # either: a ray turned by 1e-6 tells which it met.
        behind = self._behind(directions, patch)
        if len(behind):
            turned = directions[behind] + 1e-6 * np.roll(directions[behind], 1, axis=1)
            turned /= np.linalg.norm(turned, axis=1)[:, None]
            self.rays += len(behind)
            tri = self.intersector.intersects_first(np.ascontiguousarray(origins[behind]),
                                                    np.ascontiguousarray(turned))
            again = self._facing_side(turned, np.where(
                tri >= 0, self.patch_of_triangle[np.maximum(tri, 0)], -1))
            again[self._behind(turned, again)] = -1
            patch[behind] = again
        return patch

    def _behind(self, directions, patch):
        """Positions of the rays that met their patch from behind."""
        hit = np.flatnonzero(patch >= 0)
        return hit[np.einsum("ij,ij->i", directions[hit], self.normals[patch[hit]]) > 0]

    def _facing_side(self, directions, patch):
        """A sheet's two sides lie in one plane, and Embree reports either: take the side
        that faces the ray."""
        hit = np.flatnonzero(patch >= 0)
        hit = hit[self.twin[patch[hit]] >= 0]
        away = np.einsum("ij,ij->i", directions[hit], self.normals[patch[hit]]) > 0
        patch[hit[away]] = self.twin[patch[hit[away]]]
        return patch

    def _past_back_faces(self, origins, directions, patch, passes=8):
        todo = np.flatnonzero(patch >= 0)
        for _ in range(passes):
            todo = todo[np.einsum("ij,ij->i", directions[todo], self.normals[patch[todo]]) > 0]
            if not len(todo):
                break
            tri, ray, where = self.intersector.intersects_id(
                np.ascontiguousarray(origins[todo]), np.ascontiguousarray(directions[todo]),
                multiple_hits=False, return_locations=True)
            # restart just past the back face that was met
            start = np.ascontiguousarray(where + self.offset * directions[todo][ray])
            tri2 = self.intersector.intersects_first(start, np.ascontiguousarray(directions[todo][ray]))
            self.rays += 2 * len(todo)
            patch[todo] = -1
            patch[todo[ray]] = self._facing_side(
                directions[todo][ray], np.where(tri2 >= 0, self.patch_of_triangle[np.maximum(tri2, 0)], -1))
            origins = origins.copy()
            origins[todo[ray]] = start
            todo = todo[ray][tri2 >= 0]
        return patch

    def unblocked(self, origins: np.ndarray, targets: np.ndarray,
                  through_back_faces: bool = False) -> np.ndarray:
        """(r,) bool: whether each segment from origin to target is clear: the first thing
        the ray meets lies at or beyond the target (a shadow ray). ``through_back_faces``:
        surfaces met from behind do not block (see ``first_patch``)."""
        origins, targets = origins - self.centre, targets - self.centre
        if through_back_faces:
            return self._unblocked_front(origins, targets)
        d = targets - origins
        length = np.linalg.norm(d, axis=1)
        direction = d / np.where(length > 0, length, 1.0)[:, None]
        self.rays += len(origins)
        # blocked: something is met before 2 offsets short of the target
        reach = np.maximum(length - 2 * self.offset, 0.0).astype(np.float32)
        hit = self._occluders.run(origins.astype(np.float32), direction.astype(np.float32),
                                  dists=reach, query="OCCLUDED")
        return np.asarray(hit) < 0

    def _unblocked_front(self, origins, targets, passes=8):
        d = targets - origins
        length = np.linalg.norm(d, axis=1)
        direction = d / np.where(length > 0, length, 1.0)[:, None]
        clear = np.ones(len(origins), bool)
        start = origins.copy()
        left = length.copy()
        todo = np.arange(len(origins))
        for _ in range(passes):
            tri, ray, where = self.intersector.intersects_id(
                np.ascontiguousarray(start[todo]), np.ascontiguousarray(direction[todo]),
                multiple_hits=False, return_locations=True)
            self.rays += len(todo)
            hit = todo[ray]
            travelled = np.linalg.norm(where - start[hit], axis=1)
            before = travelled < left[hit] - 2 * self.offset
            met = self.patch_of_triangle[tri]
            facing = np.einsum("ij,ij->i", direction[hit], self.normals[met])
            facing[self.twin[met] >= 0] = -1.0        # a sheet has a side facing every ray
            clear[hit[before & (facing < 0)]] = False
            again = hit[before & (facing >= 0)]       # met from behind: go on past it
            step = travelled[before & (facing >= 0)] + self.offset
            start[again] += step[:, None] * direction[again]
            left[again] -= step
            todo = again
            if not len(todo):
                break
        return clear
