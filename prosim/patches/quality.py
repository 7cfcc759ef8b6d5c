"""Mesh quality of patches: the smallest triangle angle and the largest quad aspect ratio."""
from __future__ import annotations

import numpy as np


def triangle_angles(points: np.ndarray) -> np.ndarray:
    """(t, 3) angles in degrees of triangles given as (t, 3, 3) corner positions."""
    out = []
    for i in range(3):
        a, b, c = points[:, i], points[:, (i + 1) % 3], points[:, (i + 2) % 3]
        u, v = b - a, c - a
        cos = np.einsum("ij,ij->i", u, v) / (np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1))
        out.append(np.degrees(np.arccos(np.clip(cos, -1, 1))))
    return np.stack(out, axis=1)


def quad_aspect_ratios(points: np.ndarray) -> np.ndarray:
    """(q,) longest edge over shortest edge of quads given as (q, 4, 3)."""
    edges = np.linalg.norm(np.roll(points, -1, axis=1) - points, axis=2)
    return edges.max(axis=1) / edges.min(axis=1)


def mesh_quality(patches) -> dict:
    """Counts, min triangle angle, max quad aspect ratio and patch-size statistics."""
    quad = patches.is_quad
    tris = patches.vertices[patches.corners[~quad, :3]]
    quads = patches.vertices[patches.corners[quad]]
    edges = patches.edges()
    lengths = np.linalg.norm(patches.vertices[edges[:, 1]] - patches.vertices[edges[:, 0]], axis=1)
    return {
        "patches": int(patches.n),
        "triangles": int((~quad).sum()),
        "quads": int(quad.sum()),
        "min_triangle_angle": float(triangle_angles(tris).min()) if len(tris) else float("nan"),
        "max_quad_aspect": float(quad_aspect_ratios(quads).max()) if len(quads) else float("nan"),
        "max_edge": float(lengths.max()),
        "mean_edge": float(lengths.mean()),
    }
