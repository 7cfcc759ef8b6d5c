"""Small procedural scenes for tests."""
from build123d import Box, Pos

from prosim.scene import Body, Environment, Material

WHITE = Material("white", reflectance=(0.7, 0.7, 0.7))
RED = Material("red", reflectance=(0.7, 0.1, 0.1))
LIGHT = Material("light", reflectance=(0.5, 0.5, 0.5), emission=(5, 5, 5))

# what every lesson file starts with (MyST markdown that jupytext reads as a notebook)
LESSON_HEADER = """---
jupytext:
  text_representation:
    format_name: myst
kernelspec:
  name: python3
  display_name: Python 3
---
"""


def box_room(objects=(), size=2.0, light=True, **kwargs):
    room = Body(Pos(0, 0, size / 2) * Box(size, size, size), WHITE, "room")
    lamp = [Body(Pos(0, 0, size - 0.01) * Box(0.4, 0.4, 0.04), LIGHT, "lamp")] if light else []
    return Environment(enclosure=room, objects=[*lamp, *objects], name="test room", **kwargs)


def area_of(scene_or_patches, material_name):
    import numpy as np
    if hasattr(scene_or_patches, "triangle_material"):
        s = scene_or_patches
        k = s.material_index(material_name)
        return float(s.triangle_areas[s.triangle_material == k].sum())
    p = scene_or_patches
    k = [m.name for m in p.materials].index(material_name)
    return float(np.asarray(p.areas)[p.material == k].sum())
