"""A cube centred inside another cube, the light at the top of the outer one (images 1a, 2a, 3a).

The first scene of the original PROSIM (version 1.5, hemicube + Gauss-Seidel), used again to show
adaptive subdivision (2.0) and the convergence of progressive refinement (3.0).
"""
from build123d import Box, Pos

from prosim.scene import Body, Camera, Environment, Material

WHITE = Material("white", reflectance=(0.7, 0.7, 0.7))
BLUE = Material("blue", reflectance=(0.2, 0.3, 0.7))
LIGHT = Material("light", reflectance=(0.8, 0.8, 0.8), emission=(10.0, 10.0, 10.0))


def scene(size=2.0, inner=0.5, light=0.6):
    outer = Body(Pos(0, 0, size / 2) * Box(size, size, size), WHITE, "outer cube")
    cube = Body(Pos(0, 0, size / 2) * Box(inner, inner, inner), BLUE, "inner cube")
    lamp = Body(Pos(0, 0, size - 0.005) * Box(light, light, 0.03), LIGHT, "light")
    return Environment(enclosure=outer, objects=[cube, lamp], name="cube_in_cube",
                       camera=Camera(eye=(0.3, -0.95 * size / 2, 0.35 * size),
                                     target=(0, 0, size / 2), fov=75))
