"""PROSIM: the radiosity method, for teaching, study and use.

The pipeline (one way): ``load_scene`` -> Scene -> ``make_patches`` -> Patches ->
``form_factors`` -> FormFactors -> ``solve`` -> Solution -> ``render``.
"""
import inspect

from .errors import (FileError, FormFactorError, MaterialError, MemoryShortError, MeshError,
                     ProsimError, RenderError, SceneError, SceneFileError, SolverError)
from .export import export
from .formfactors import form_factors, view_factor
from .materials import Material
from .patches import make_patches
from .records import Camera, FormFactors, Patches, Scene, Solution
# the function, not the subpackage, is ``prosim.render`` (pyvista is imported when it draws)
from .render import render
from .scene.loader import load_scene
from .solvers import solve as _solve_system
from . import adaptive, hierarchical  # noqa: F401 (so that prosim.adaptive.refine works)


def solve(patches: Patches, form_factors: FormFactors | None = None, solver="gauss_seidel",
          **knobs) -> Solution:
    """Radiosities of ``patches``: :func:`prosim.solvers.solve` (its parameters, a solver
    of ``prosim.solvers.SOLVERS`` or "auto"), or with ``solver="hierarchical"``
    :func:`prosim.hierarchical.solve`, which makes its own links (give no form factors;
    its knobs: eps, min_area, max_elements, ..., tol, max_steps) and returns the Solution
    on its leaves (``prosim.hierarchical.solve(...).patch_radiosity`` has each patch's
    area mean, and the links)."""
    if solver == "hierarchical":
        if form_factors is not None:
            raise SolverError("solver 'hierarchical' makes its own links between nodes and "
                              "clusters; call prosim.solve(patches, None, 'hierarchical', "
                              "eps=...) without form factors")
        valid = sorted(inspect.signature(hierarchical.solve).parameters)
        valid.remove("patches")
        unknown = sorted(set(knobs) - set(valid))
        if unknown:
            raise SolverError(f"solver 'hierarchical' has no knobs {unknown}; its knobs are "
                              f"{valid}")
        return hierarchical.solve(patches, **knobs).solution
    return _solve_system(patches, form_factors, solver, **knobs)


__version__ = "0.1.0"
__all__ = ["load_scene", "make_patches", "form_factors", "view_factor", "solve", "render",
           "export", "Scene",
           "Patches", "FormFactors", "Solution", "Camera", "Material",
           "ProsimError", "SceneError", "SceneFileError", "MaterialError", "MeshError",
           "FormFactorError", "SolverError", "FileError", "RenderError", "MemoryShortError"]
