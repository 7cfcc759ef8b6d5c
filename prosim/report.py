"""Reports: plain-text summaries of scenes and patches (what `prosim info` prints), and
records as strict JSON (what ``prosim compare`` and ``prosim bench`` write)."""
from __future__ import annotations

import json
import math

import numpy as np

from .records import Patches, Scene


def scene_summary(scene: Scene, patches: Patches) -> str:
    q = patches.quality()
    lines = [f"scene {scene.name}  ({scene.source})"]
    if scene.parameters:
        lines.append("parameters: " + ", ".join(f"{k}={v}" for k, v in scene.parameters.items()))
    lo, hi = scene.bounds
    lines.append(f"size {np.round(hi - lo, 4).tolist()}  faceting tolerance {scene.tolerance:g}")
    lines.append(f"{q['patches']} patches ({q['quads']} quads, {q['triangles']} triangles), "
                 f"mean edge {q['mean_edge']:.4g}, max edge {q['max_edge']:.4g}")
    lines.append("")
    lines.append(f"{'material':22s} {'patches':>8s} {'area':>10s} {'reflectance':>20s} "
                 f"{'emitted power (r g b)':>26s}")
    total = np.zeros(3)
    for k, m in enumerate(patches.materials):
        sel = patches.material == k
        area = patches.areas[sel].sum()
        power = np.array(m.emission) * area
        total += power
        rho = " ".join(f"{v:.3g}" for v in m.reflectance)
        pw = " ".join(f"{v:.4g}" for v in power) if m.is_emitter else "-"
        extra = f"  tau {' '.join(f'{v:.3g}' for v in m.transmittance)}" if m.is_transparent else ""
        lines.append(f"{m.name:22s} {int(sel.sum()):8d} {area:10.4f} {rho:>20s} {pw:>26s}{extra}")
    lines.append(f"{'total':22s} {patches.n:8d} {patches.areas.sum():10.4f} {'':>20s} "
                 f"{' '.join(f'{v:.4g}' for v in total):>26s}")
    lines.append("")
    lines.append(f"mesh quality: min triangle angle {q['min_triangle_angle']:.1f} deg, "
                 f"max quad aspect ratio {q['max_quad_aspect']:.2f}")
    open_edges = len(patches.open_edges())
    lines.append("closed: yes (every patch edge is shared by exactly two patches)" if open_edges == 0
                 else f"closed: NO ({open_edges} open edges)")
    sides = int((patches.twin >= 0).sum())
    if sides:
        lines.append(f"sheets: {sides // 2} facets of no thickness, two sides each ({sides} "
                     "patches, each side its own radiosity)")
    return "\n".join(lines)


def to_json(record) -> str:
    """Strict JSON of a record of dicts, lists, numbers and numpy values; nan and inf (no
    JSON number) become null."""
    def plain(value):
        if isinstance(value, dict):
            return {str(k): plain(v) for k, v in value.items()}
        if isinstance(value, (list, tuple, np.ndarray)):
            return [plain(v) for v in value]
        if isinstance(value, (np.integer, np.bool_)):
            return value.item()
        if isinstance(value, (float, np.floating)):
            return float(value) if math.isfinite(value) else None
        return value
    return json.dumps(plain(record), indent=1, allow_nan=False)
