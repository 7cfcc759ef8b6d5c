"""The furnace: a closed box whose every surface has the same reflectance and emission.

The radiosity test case with a closed form: every patch has B = E / (1 - rho).
"""
from build123d import Box, Pos

from prosim.scene import Body, Camera, Environment, Material


def scene(size=1.0, reflectance=0.5, emission=1.0):
    furnace = Material("furnace", reflectance=(reflectance,) * 3, emission=(emission,) * 3)
    box = Body(Pos(0, 0, size / 2) * Box(size, size, size), furnace, "furnace")
    return Environment(enclosure=box, name="furnace",
                       camera=Camera(eye=(0, -0.45 * size, 0.5 * size), target=(0, 0, 0.5 * size),
                                     fov=80))
