"""Scene -> Patches: planar regions, conforming patch meshing, mesh quality."""
from ..geometry import mesh_quality
from .hierarchy import Hierarchy
from .meshing import default_max_edge, make_patches
from .regions import find_regions

__all__ = ["make_patches", "default_max_edge", "mesh_quality", "find_regions", "Hierarchy"]
