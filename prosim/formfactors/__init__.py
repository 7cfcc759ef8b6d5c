"""Patches -> FormFactors, by interchangeable methods (one file each, file name = key).

``form_factors(patches, method, **knobs)`` runs one; ``METHODS`` maps names to classes;
``view_factor`` answers the heat-transfer question between two surfaces.
"""
from __future__ import annotations

import numpy as np

from ..materials import Material
from ..records import FormFactors, Patches
from ..registry import instantiate
from .analytic import Analytic
from .base import FormFactorError, FormFactorMethod
from .hemicube import Hemicube
from .hybrid import Hybrid
from .nishita import Nishita
from .nusselt import Nusselt
from .raycast import RayCast
from .surfaces import GROUP, RATIO, surface_exchange

METHODS: dict[str, type[FormFactorMethod]] = {
    cls.name: cls for cls in (Analytic, Hemicube, Hybrid, Nishita, Nusselt, RayCast)}
DEFAULT_METHOD = "hemicube"   # sees occlusion; analytic is the unoccluded reference


def get_method(method: str | FormFactorMethod = DEFAULT_METHOD, **knobs) -> FormFactorMethod:
    """A method instance from its registry name and knobs (an instance passes through)."""
    if isinstance(method, FormFactorMethod):
        if knobs:
            raise FormFactorError(f"knobs {sorted(knobs)} given with a ready {method.name!r} "
                                  "method; set them on the method instead")
        return method
    return instantiate(METHODS, method, knobs, "form-factor method", FormFactorError)


def form_factors(patches: Patches, method: str | FormFactorMethod = DEFAULT_METHOD,
                 progress: bool = False, back="auto", **knobs) -> FormFactors:
    """The (n, n) form-factor matrix of ``patches`` by ``method`` (see ``METHODS``), and the
    transmission factors of the patches that transmit (``back``, see
    :meth:`FormFactorMethod.matrix`)."""
    return get_method(method, **knobs).matrix(patches, progress=progress, back=back)


SURFACE_PAIRS = 250_000    # above this many pairs, view_factor("auto") takes the fast path


class ViewFactor(float):
    """A view factor (a float) that says how it was computed: ``method`` (the registry
    name), ``knobs`` and ``reason`` (why ``method="auto"`` chose it)."""

    def __new__(cls, value: float, method: str, knobs: dict, reason: str):
        factor = super().__new__(cls, value)
        factor.method, factor.knobs, factor.reason = method, dict(knobs), reason
        return factor


def view_factor(emitter, receiver, obstacles=(), method: str = "auto", **knobs) -> ViewFactor:
    """The view factor from one surface to another, area-weighted over their patches.

    Parameters
    ----------
    emitter, receiver : list of (k, 3) polygons, a trimesh.Trimesh, or Patches
        Planar polygons (any k >= 3, convex or not), counter-clockwise seen from the side
        they radiate to; those that are not triangles or convex quads are split into
        triangles (:meth:`Patches.from_polygons`), which the contour integrals of the exact
        methods sum back to the whole polygon's factor.
    obstacles : same kinds, or a list of Patches or trimesh.Trimesh, optional
        Surfaces that may block the view (needs a method that handles occlusion).
    method : str, default "auto"
        A registered form-factor method, or "auto": ``analytic`` (exact) without obstacles,
        ``nishita`` with them (exact shadows of convex obstacles; it casts rays for the
        others), each with its default knobs unless ``knobs`` are given. Without obstacles
        and with more than ``SURFACE_PAIRS`` pairs of polygons, "auto" integrates only the
        near pairs exactly and the far ones by the kernel at their centroids
        (:mod:`prosim.formfactors.surfaces`: meshes of 10^4 triangles in seconds).

    Returns
    -------
    ViewFactor
        The factor, a float, with the ``method`` used and why.
    """
    parts = [_polygons(emitter, "emitter"), _polygons(receiver, "receiver")]
    parts += [_polygons(o, "obstacle") for o in _surfaces(obstacles)]
    pairs = len(parts[0]) * len(parts[1])
    surfaces = method == "auto" and not knobs and pairs > SURFACE_PAIRS
    if method == "auto":
        method, reason = (("nishita", "obstacles: exact shadows of convex ones, rays for the "
                           "others") if len(parts) > 2 else ("analytic", "no obstacles: exact"))
    else:
        reason = "given"
    chosen = get_method(method, **knobs)
    if len(parts) > 2 and not chosen.handles_occlusion:
        seeing = ", ".join(k for k, c in METHODS.items() if c.handles_occlusion)
        raise FormFactorError(f"method {chosen.name!r} ignores occlusion, so obstacles would be "
                              f"silently ignored; use a method that handles occlusion ({seeing}),"
                              " or method='auto'")
    grey = Material("surface", reflectance=(0.5, 0.5, 0.5))
    polygons = [p for part in parts for p in part]
    patches = Patches.from_polygons(polygons, grey, name="view factor")
    n_e, n_r = len(parts[0]), len(parts[1])
    emit = np.flatnonzero(patches.region < n_e)
    receive = (patches.region >= n_e) & (patches.region < n_e + n_r)
    if surfaces:
        obstacles = None
        if len(parts) > 2:
            obstacles = Patches.from_polygons([p for part in parts[2:] for p in part], grey,
                                              name="obstacles")
        exchange, exact = surface_exchange(patches, emit, np.flatnonzero(receive),
                                           obstacles=obstacles)
        seen = ("no obstacles" if obstacles is None else
                f"{obstacles.n} obstacle patches seen by shadow rays between the centroids, "
                f"probed for groups of {GROUP} first")
        return ViewFactor(exchange / patches.areas[emit].sum(), "surfaces", {},
                          f"{seen}; {pairs} pairs: the {exact} nearer than {RATIO:g} "
                          "times their radii exact, the rest by Gauss rules or the kernel at "
                          "their centroids (prosim.formfactors.surfaces; within 1e-4 measured)")
    rows = np.stack([chosen.row(patches, i) for i in emit])
    areas = patches.areas[emit]
    value = float((areas * rows[:, receive].sum(axis=1)).sum() / areas.sum())
    return ViewFactor(value, chosen.name, knobs, reason)


def _is_surface(thing) -> bool:
    return isinstance(thing, Patches) or (hasattr(thing, "faces") and hasattr(thing, "vertices"))


def _surfaces(obstacles) -> list:
    """The obstacles as a list of surfaces: one Patches or trimesh.Trimesh, a list of them,
    or a list of polygons (one surface)."""
    if _is_surface(obstacles):
        return [obstacles]
    obstacles = list(obstacles)
    if not obstacles or all(_is_surface(o) for o in obstacles):
        return obstacles
    return [obstacles]


def _polygons(surface, what):
    if isinstance(surface, Patches):
        return list(surface.polygons()[:, :, :][i][: 4 if surface.is_quad[i] else 3]
                    for i in range(surface.n))
    if hasattr(surface, "faces") and hasattr(surface, "vertices"):  # a trimesh.Trimesh
        return [np.asarray(surface.vertices)[f] for f in np.asarray(surface.faces)]
    try:
        polygons = [np.asarray(p, dtype=float) for p in surface]
    except TypeError:
        raise FormFactorError(f"view_factor: the {what} must be a list of (k, 3) polygons, a "
                              f"trimesh.Trimesh or Patches, got {type(surface).__name__}") from None
    if not polygons:
        raise FormFactorError(f"view_factor: the {what} has no polygons")
    return polygons


__all__ = ["form_factors", "view_factor", "ViewFactor", "get_method", "METHODS",
           "FormFactorMethod",
           "FormFactorError", "FormFactors"]
