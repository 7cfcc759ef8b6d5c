"""PROSIM: the radiosity method, for teaching, study and use.

The pipeline (one way): ``load_scene`` -> Scene -> ``make_patches`` -> Patches ->
``form_factors`` -> FormFactors -> ``solve`` -> Solution -> ``render``.
"""
from .errors import (FileError, FormFactorError, MaterialError, MemoryShortError, MeshError,
                     ProsimError, RenderError, SceneError, SceneFileError, SolverError)
from .formfactors import form_factors, view_factor
from .materials import Material
from .patches import make_patches
from .records import Camera, FormFactors, Patches, Scene, Solution
# the function, not the subpackage, is ``prosim.render`` (pyvista is imported when it draws)
from .render import render
from .scene.loader import load_scene
from .solvers import solve

__version__ = "0.1.0"
__all__ = ["load_scene", "make_patches", "form_factors", "view_factor", "solve", "render", "Scene",
           "Patches", "FormFactors", "Solution", "Camera", "Material",
           "ProsimError", "SceneError", "SceneFileError", "MaterialError", "MeshError",
           "FormFactorError", "SolverError", "FileError", "RenderError", "MemoryShortError"]
