"""PROSIM: the radiosity method, for teaching, study and use.

The pipeline (one way): ``load_scene`` -> Scene -> ``make_patches`` -> Patches -> ...
"""
from .errors import MaterialError, MeshError, ProsimError, SceneError, SceneFileError
from .materials import Material
from .patches import make_patches
from .records import Camera, Patches, Scene
from .scene.loader import load_scene

__version__ = "0.1.0"
__all__ = ["load_scene", "make_patches", "Scene", "Patches", "Camera", "Material",
           "ProsimError", "SceneError", "SceneFileError", "MaterialError", "MeshError"]
