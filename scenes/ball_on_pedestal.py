"""A ball resting on a pedestal, lit by the front face of the room (image 1b).

The light is the room's front wall (y = -size / 2): the camera looks from a back corner, so
that the glowing wall shows on the left, and the ball and pedestal in its light.
"""
import math

from build123d import Axis, Box, Pos, Sphere

from prosim.scene import Body, Camera, Environment, Material

WALLS = Material("walls", reflectance=(0.65, 0.65, 0.6))
FLOOR = Material("floor", reflectance=(0.3, 0.3, 0.35))
STONE = Material("pedestal", reflectance=(0.6, 0.55, 0.5))
BALL = Material("ball", reflectance=(0.7, 0.15, 0.1))
LIGHT = Material("front light", reflectance=(0.5, 0.5, 0.5), emission=(3.0, 3.0, 3.0))


def scene(size=3.0, radius=0.3, pedestal=0.9, tolerance=0.015):
    box = Pos(0, 0, size / 2) * Box(size, size, size)
    by_z, by_y = box.faces().sort_by(Axis.Z), box.faces().sort_by(Axis.Y)
    room = Body(box, WALLS, "room").paint(by_z[0], FLOOR).paint(by_y[0], LIGHT)
    stand = Body(Pos(0, 0, pedestal / 2) * Box(0.4, 0.4, pedestal), STONE, "pedestal")
    # the ball sits in a shallow seat: a circle of contact 30 degrees from its lowest point, not
    # a single point (a tangent contact leaves slivers), and halfway between two of its rings
    # of facets (a cut just past a ring leaves a thin strip that needs many patches)
    sunk = radius * (1 - math.cos(math.radians(30)))
    ball = Body(Pos(0, 0, pedestal + radius - sunk) * Sphere(radius), BALL, "ball")
    return Environment(enclosure=room, objects=[stand, ball], tolerance=tolerance,
                       name="ball_on_pedestal",
                       camera=Camera(eye=(0.38 * size, 0.32 * size, 1.75), target=(-0.3, -0.45, 1.0),
                                     fov=62))
