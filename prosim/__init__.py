"""PROSIM: the radiosity method, for teaching, study and use.

The pipeline (one way): ``load_scene`` -> Scene -> ``make_patches`` -> Patches -> ...
"""
from .errors import MaterialError, MeshError, ProsimError, SceneError, SceneFileError
from .materials import Material
from .patches import make_patches
from .records import Camera, FormFactors, Patches, Scene, Solution
# the function, not the subpackage, is ``prosim.render`` (pyvista is imported when it draws)
from .render import render
from .scene.loader import load_scene


def form_factors(patches, method="hemicube", progress=False, back="auto", **knobs):
    """The form-factor matrix of ``patches`` (see :mod:`prosim.formfactors`)."""
    from .formfactors import form_factors as compute
    return compute(patches, method, progress=progress, back=back, **knobs)


def view_factor(emitter, receiver, obstacles=(), method="analytic", **knobs):
    """The view factor between two surfaces (see :func:`prosim.formfactors.view_factor`)."""
    from .formfactors import view_factor as compute
    return compute(emitter, receiver, obstacles, method, **knobs)


def solve(patches, form_factors=None, solver="gauss_seidel", **kwargs):
    """Radiosities of ``patches`` (see :func:`prosim.solvers.solve`)."""
    from .solvers import solve as run
    return run(patches, form_factors, solver, **kwargs)


__version__ = "0.1.0"
__all__ = ["load_scene", "make_patches", "form_factors", "view_factor", "solve", "render", "Scene",
           "Patches", "FormFactors", "Solution", "Camera", "Material",
           "ProsimError", "SceneError", "SceneFileError", "MaterialError", "MeshError"]
