"""A hollow square-based pyramid with diffusely transparent faces, the light inside its base (image 2b).

The pyramid's walls are a thin shell (outer pyramid minus the same pyramid lowered by
``wall / n_z``, so inner and outer faces are parallel); the lamp is a thin emitting tile on the
floor inside. The cavity is closed: light reaches the room only through the walls (transmission).
"""
from build123d import Box, Pos

from prosim.scene import Body, Camera, Environment, Material, difference, pyramid

WALLS = Material("walls", reflectance=(0.7, 0.7, 0.7))
GLASS = Material("frosted glass", reflectance=(0.25, 0.25, 0.2), transmittance=(0.6, 0.55, 0.45))
LAMP = Material("lamp", reflectance=(0.5, 0.5, 0.5), emission=(20.0, 18.0, 14.0))


def scene(size=3.0, base=1.0, height=0.9, wall=0.02):
    room = Body(Pos(0, 0, size / 2) * Box(size, size, size), WALLS, "room")
    n_z = (base / 2) / ((base / 2) ** 2 + height ** 2) ** 0.5  # z part of a face normal
    outer = Body(pyramid(base, base, height), GLASS, "pyramid")
    inner = Body(Pos(0, 0, -wall / n_z) * pyramid(base, base, height), GLASS, "cavity")
    shell = difference(outer, inner, name="hollow pyramid")
    tile = Body(Pos(0, 0, 0.005) * Box(0.4 * base, 0.4 * base, 0.01), LAMP, "lamp")
    return Environment(enclosure=room, objects=[shell, tile], name="hollow_pyramid",
                       camera=Camera(eye=(0.4, -size / 2 + 0.1, 1.4), target=(0, 0, 0.35), fov=55))
