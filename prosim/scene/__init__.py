"""CSG scripts and mesh files -> Scene: materials, material-tagged build123d bodies and
meshes, manifold booleans."""
from ..materials import Material
from ..records import Camera
from .csg import Body, difference, intersection, pyramid, union
from .sheet import Sheet
from .environment import Environment
from .loader import available_scenes, load_environment, load_scene
from .meshes import from_mesh

__all__ = ["Material", "Camera", "Body", "Sheet", "union", "difference", "intersection", "pyramid",
           "Environment", "load_scene", "load_environment", "available_scenes", "from_mesh"]
