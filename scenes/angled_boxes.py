"""Two parallelepipeds at an angle to each other, to show shadows (image 3b).

A tall and a long box on the floor, turned 30 and -20 degrees, under one ceiling panel.
"""
from build123d import Box, Pos, Rot

from prosim.scene import Body, Camera, Environment, Material

WALLS = Material("walls", reflectance=(0.7, 0.7, 0.68))
RED = Material("red box", reflectance=(0.7, 0.2, 0.15))
YELLOW = Material("yellow box", reflectance=(0.7, 0.65, 0.2))
LIGHT = Material("light", reflectance=(0.8, 0.8, 0.8), emission=(8.0, 8.0, 8.0))


def scene(size=4.0, height=3.0):
    room = Body(Pos(0, 0, height / 2) * Box(size, size, height), WALLS, "room")
    tall = Body(Pos(-0.5, 0.3, 0.6) * Rot(0, 0, 30) * Box(0.5, 0.5, 1.2), RED, "tall box")
    long_ = Body(Pos(0.6, -0.2, 0.2) * Rot(0, 0, -20) * Box(1.2, 0.4, 0.4), YELLOW, "long box")
    light = Body(Pos(0.8, 0.6, height - 0.01) * Box(0.8, 0.8, 0.04), LIGHT, "ceiling light")
    return Environment(enclosure=room, objects=[tall, long_, light], name="angled_boxes",
                       camera=Camera(eye=(-0.6, -size / 2 + 0.1, 1.5), target=(0.2, 0.4, 1.3), fov=70))
