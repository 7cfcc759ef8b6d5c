"""The Cornell box: the published geometry (Cornell Program of Computer Graphics) and reflectances.

Coordinates are the published ones in millimetres (x right, y up, z into the box), converted
to metres with z up by the rotation (x, y, z)_Cornell -> (556 - x, z, y) / 1000, so the red
wall is on the left as in the published view. The room is the published
556 x 548.8 x 559.2 box (its walls deviate from a rectangle by at most 3.2 mm); the short and
tall blocks use the published corner coordinates; the light is the published 130 x 105 mm
opening, as a panel 5 mm deep. The camera is the published one; the box's front wall, which
the published box leaves open, faces away from it and is not drawn. RGB reflectances are the usual reduction of the published
spectral data (white 0.725/0.71/0.68, red 0.63/0.065/0.05, green 0.14/0.45/0.091).
"""
from build123d import Axis, Box, Polygon, Pos, extrude

from prosim.scene import Body, Camera, Environment, Material

WHITE = Material("white", reflectance=(0.725, 0.71, 0.68))
RED = Material("red", reflectance=(0.63, 0.065, 0.05))
GREEN = Material("green", reflectance=(0.14, 0.45, 0.091))
LIGHT = Material("light", reflectance=(0.78, 0.78, 0.78), emission=(17.0, 12.0, 4.0))

SHORT_BLOCK = [(130.0, 65.0), (82.0, 225.0), (240.0, 272.0), (290.0, 114.0)]   # (x, z), height 165
TALL_BLOCK = [(423.0, 247.0), (265.0, 296.0), (314.0, 456.0), (472.0, 406.0)]  # height 330


def block(corners_mm, height_mm, name):
    points = [((556.0 - x) / 1000, z / 1000) for x, z in corners_mm]
    twice_area = sum(x0 * y1 - x1 * y0 for (x0, y0), (x1, y1) in zip(points, points[1:] + points[:1]))
    if twice_area < 0:  # counter-clockwise, so that the extrusion goes up
        points = points[::-1]
    return Body(extrude(Polygon(*points, align=None), amount=height_mm / 1000), WHITE, name)


def scene():
    w, d, h = 0.556, 0.5592, 0.5488
    box = Pos(w / 2, d / 2, h / 2) * Box(w, d, h)
    by_x = box.faces().sort_by(Axis.X)
    room = Body(box, WHITE, "room").paint(by_x[0], RED).paint(by_x[-1], GREEN)
    # the published light: x 213..343, z 227..332 (mm), just under the ceiling
    light = Body(Pos(0.556 - 0.278, 0.2795, h - 0.0025 + 0.005) * Box(0.130, 0.105, 0.015), LIGHT, "light")
    return Environment(enclosure=room, objects=[block(SHORT_BLOCK, 165, "short block"),
                                                block(TALL_BLOCK, 330, "tall block"), light],
                       name="cornell_box",
                       # the published camera: at (278, 273, -800) mm, in front of the open
                       # side, looking along z with a 39.3 degree field (35 mm lens, 25 mm film)
                       camera=Camera(eye=(0.278, -0.8, 0.273), target=(0.278, 0.0, 0.273),
                                     fov=39.3))
