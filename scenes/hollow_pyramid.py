"""A hollow square-based pyramid with diffusely transparent faces, the light inside its base (image 2b).

By default the pyramid is a thin sheet of frosted glass (``wall=0``): four triangles standing
on the floor, each with two sides of its own radiosity; light reaches the room only through
them (diffuse transmission, equation (4) of the original paper). With ``wall > 0`` it is a
solid shell instead (outer pyramid minus the same pyramid lowered by ``wall / n_z``, so inner
and outer faces are parallel), whose faces transmit through the wall by back form factors.
The lamp is a thin emitting tile on the floor inside.
"""
from build123d import Box, Pos

from prosim.scene import Body, Camera, Environment, Material, Sheet, difference, pyramid

WALLS = Material("walls", reflectance=(0.7, 0.7, 0.7))
GLASS = Material("frosted glass", reflectance=(0.25, 0.25, 0.2), transmittance=(0.6, 0.55, 0.45))
LAMP = Material("lamp", reflectance=(0.5, 0.5, 0.5), emission=(20.0, 18.0, 14.0))


def scene(size=3.0, base=1.0, height=0.9, wall=0.0):
    room = Body(Pos(0, 0, size / 2) * Box(size, size, size), WALLS, "room")
    if wall > 0:
        n_z = (base / 2) / ((base / 2) ** 2 + height ** 2) ** 0.5  # z part of a face normal
        outer = Body(pyramid(base, base, height), GLASS, "pyramid")
        inner = Body(Pos(0, 0, -wall / n_z) * pyramid(base, base, height), GLASS, "cavity")
        glass = difference(outer, inner, name="hollow pyramid")
    else:
        glass = Sheet(pyramid(base, base, height).faces()[:4], GLASS, "hollow pyramid")
    tile = Body(Pos(0, 0, 0.005) * Box(0.4 * base, 0.4 * base, 0.01), LAMP, "lamp")
    return Environment(enclosure=room, objects=[glass, tile], name="hollow_pyramid",
                       camera=Camera(eye=(0.4, -size / 2 + 0.1, 1.4), target=(0, 0, 0.35), fov=55))
