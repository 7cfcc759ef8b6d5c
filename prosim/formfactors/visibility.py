"""Ray casting against the patches, shared by the methods that see occlusion (Embree).

Rays are batched through trimesh's Embree intersector (embreex): millions per second, the
first hit of each ray, reported as a patch index. Embree works in single precision, so rays
start a small distance off their patch (``offset``).
"""
from __future__ import annotations

import weakref

import numpy as np

from ..records import Patches

_CACHE: dict[int, tuple] = {}


class Visibility:
    """First-hit queries against a set of patches.

    Parameters
    ----------
    patches : Patches
    """

    def __init__(self, patches: Patches):
        from trimesh.ray.ray_pyembree import RayMeshIntersector

        mesh = patches.to_trimesh()
        self.patch_of_triangle = np.asarray(mesh.metadata["patch"])
        self.intersector = RayMeshIntersector(mesh)
        self.scale = float(np.ptp(patches.vertices, axis=0).max())
        self.offset = 1e-6 * self.scale
        self.rays = 0

    @classmethod
    def of(cls, patches: Patches) -> "Visibility":
        """The (cached) intersector for ``patches``: building it costs a BVH."""
        key = id(patches)
        hit = _CACHE.get(key)
        if hit is not None and hit[0]() is patches:
            return hit[1]
        vis = cls(patches)
        _CACHE[key] = (weakref.ref(patches, lambda _: _CACHE.pop(key, None)), vis)
        return vis

    def first_patch(self, origins: np.ndarray, directions: np.ndarray) -> np.ndarray:
        """(r,) int: the patch each ray hits first, -1 where it escapes.

        Parameters
        ----------
        origins, directions : (r, 3) float
        """
        self.rays += len(origins)
        tri = self.intersector.intersects_first(np.ascontiguousarray(origins),
                                                np.ascontiguousarray(directions))
        return np.where(tri >= 0, self.patch_of_triangle[np.maximum(tri, 0)], -1)

    def unblocked(self, origins: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """(r,) bool: whether each segment from origin to target is clear: the first thing
        the ray meets lies at or beyond the target (a shadow ray)."""
        d = targets - origins
        length = np.linalg.norm(d, axis=1)
        direction = d / np.where(length > 0, length, 1.0)[:, None]
        tri, ray, where = self.intersector.intersects_id(
            np.ascontiguousarray(origins), np.ascontiguousarray(direction),
            multiple_hits=False, return_locations=True)
        self.rays += len(origins)
        clear = np.ones(len(origins), bool)
        distance = np.linalg.norm(where - origins[ray], axis=1)
        clear[ray] = distance >= length[ray] - 2 * self.offset
        return clear
