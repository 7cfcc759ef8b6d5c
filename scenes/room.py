"""A simple room: a table, a bookshelf, a lamp with a lampshade on the table, two ceiling luminaires.

The scene of the original PROSIM's image 2c (version 2.0). Metres; z is up.
"""
from build123d import Axis, Box, Cone, Cylinder, Pos, Rot, Sphere

from prosim.scene import Body, Camera, Environment, Material, difference, union

WALLS = Material("walls", reflectance=(0.75, 0.73, 0.68))
FLOOR = Material("floor", reflectance=(0.45, 0.35, 0.25))
CEILING = Material("ceiling", reflectance=(0.8, 0.8, 0.8))
WOOD = Material("wood", reflectance=(0.55, 0.38, 0.22))
SHADE = Material("lampshade", reflectance=(0.85, 0.8, 0.6))
METAL = Material("metal", reflectance=(0.4, 0.4, 0.42))
BULB = Material("bulb", reflectance=(0.8, 0.8, 0.8), emission=(12.0, 10.0, 7.0))
LUMINAIRE = Material("luminaire", reflectance=(0.8, 0.8, 0.8), emission=(6.0, 6.0, 6.0))


def table(x, y, width=1.4, depth=0.8, height=0.75, top=0.04, leg=0.06):
    parts = [Body(Pos(x, y, height - top / 2) * Box(width, depth, top), WOOD, "table top")]
    for sx in (-1, 1):
        for sy in (-1, 1):
            lx, ly = x + sx * (width / 2 - leg), y + sy * (depth / 2 - leg)
            parts.append(Body(Pos(lx, ly, (height - top) / 2) * Box(leg, leg, height - top),
                              WOOD, "table leg"))
    return union(*parts, name="table")


def bookshelf(x, y, width=1.0, depth=0.35, height=1.8, board=0.03, shelves=4):
    """A carcass with open compartments: a box minus one box per compartment (CSG difference)."""
    carcass = Body(Pos(x, y, height / 2) * Box(width, depth, height), WOOD, "bookshelf")
    gap = (height - board) / shelves - board
    cuts = []
    for k in range(shelves):
        z = board + k * (gap + board) + gap / 2
        cuts.append(Body(Pos(x, y - board, z) * Box(width - 2 * board, depth, gap), WOOD, "compartment"))
    return difference(carcass, *cuts, name="bookshelf")


def lamp(x, y, z, shade_height=0.22):
    base = Body(Pos(x, y, z + 0.01) * Cylinder(0.08, 0.02), METAL, "lamp base")
    stem = Body(Pos(x, y, z + 0.02 + 0.15) * Box(0.02, 0.02, 0.3), METAL, "lamp stem")
    bulb = Body(Pos(x, y, z + 0.39) * Sphere(0.04), BULB, "bulb")
    outer = Body(Pos(x, y, z + 0.28 + shade_height / 2) * Cone(0.16, 0.09, shade_height), SHADE)
    inner = Body(Pos(x, y, z + 0.28 + shade_height / 2) * Cone(0.15, 0.08, shade_height + 0.01), SHADE)
    return union(base, stem, bulb, difference(outer, inner, name="lampshade"), name="lamp")


def enclosure(width, depth, height):
    """The room box, its bottom face painted as floor and its top face as ceiling."""
    box = Pos(width / 2, depth / 2, height / 2) * Box(width, depth, height)
    faces = box.faces().sort_by(Axis.Z)
    return Body(box, WALLS, "room").paint(faces[0], FLOOR).paint(faces[-1], CEILING)


def luminaires(width, depth, height, drop=0.03):
    """Two ceiling panels hanging ``drop`` below the ceiling; they reach into it, never flush."""
    return [Body(Pos(width * f, depth / 2, height - drop / 2 + 0.01) * Box(0.6, 0.6, drop + 0.02),
                 LUMINAIRE, f"luminaire {k + 1}") for k, f in enumerate((0.3, 0.7))]


EVENING_LUMINAIRE = Material("luminaire (dimmed)", reflectance=(0.8, 0.8, 0.8),
                             emission=(1.5, 1.3, 1.0))


def scene(width=5.0, depth=4.0, height=2.8, tolerance=0.02, evening=False):
    """``evening=True``: the luminaires dimmed and warm, the table turned towards the shelf."""
    tx, ty = width * 0.6, depth * 0.45
    room = enclosure(width, depth, height)
    lights = luminaires(width, depth, height)
    furniture = [table(tx, ty), lamp(tx + 0.35, ty + 0.15, 0.75)]
    if evening:
        lights = [light.painted(EVENING_LUMINAIRE) for light in lights]
        furniture = [f.moved(Pos(tx, ty, 0) * Rot(0, 0, 25) * Pos(-tx, -ty, 0)).moved(Pos(-1.0, 0.3, 0))
                     for f in furniture]
    objects = [*lights, *furniture, bookshelf(0.9, depth - 0.175)]
    return Environment(enclosure=room, objects=objects, tolerance=tolerance,
                       name="room_evening" if evening else "room",
                       # from the corner by the door: the luminaires, the table and the shelf
                       camera=Camera(eye=(width * 0.06, depth * 0.05, 1.6),
                                     target=(width * 0.6, depth * 0.65, 1.5), fov=70))
