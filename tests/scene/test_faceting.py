"""Facets of curved primitives: closed, within the chordal tolerance, and well shaped."""
import math

import numpy as np
import pytest
from build123d import Box, Cone, Cylinder, Pos, Rot, Sphere, Torus, Wedge

from prosim import make_patches
from prosim.geometry import quad_aspect_ratios, triangle_angles
from prosim.scene import Body, pyramid
from prosim.scene.faceting import facet_solid
from prosim.scene.tessellate import check_watertight, tessellate
from tests.helpers import RED, box_room


def distance_to_surface(kind, p):
    """Distance of (k, 3) points to the primitive's curved surface, placed at the origin, z up."""
    rho, z = np.hypot(p[:, 0], p[:, 1]), p[:, 2]
    if kind == "cylinder":        # Cylinder(0.5, 1.2)
        return np.abs(rho - 0.5)
    if kind == "cone":            # Cone(0.4, 0.1, 0.6): radius 0.4 at z = -0.3, 0.1 at z = 0.3
        a = math.atan2(0.3, 0.6)  # half-angle
        return np.abs((rho - (0.25 - 0.5 * z)) * math.cos(a))
    if kind == "sphere":          # Sphere(0.4)
        return np.abs(np.hypot(rho, z) - 0.4)
    return np.abs(np.hypot(rho - 0.5, z) - 0.15)  # Torus(0.5, 0.15)


SHAPES = {"cylinder": lambda: Cylinder(0.5, 1.2), "cone": lambda: Cone(0.4, 0.1, 0.6),
          "sphere": lambda: Sphere(0.4), "torus": lambda: Torus(0.5, 0.15)}


@pytest.mark.parametrize("tolerance", [0.02, 0.004])
@pytest.mark.parametrize("kind", sorted(SHAPES))
def test_curved_facets_meet_the_chordal_tolerance(kind, tolerance):
    shape = SHAPES[kind]()
    vertices, triangles, face = facet_solid(shape, tolerance)
    curved = [k for k, f in enumerate(shape.faces()) if f.geom_type.name.lower() == kind]
    t = vertices[triangles[np.isin(face, curved)]]
    assert np.abs(distance_to_surface(kind, t.reshape(-1, 3))).max() < 1e-9  # corners on it
    # the farthest point of a planar facet from a convex surface: the centroid of a triangle
    # or the midpoint of a quad's diagonal (an edge of its two triangles)
    samples = np.concatenate([t.mean(axis=1), (t + np.roll(t, 1, axis=1)).reshape(-1, 3) / 2])
    deviation = distance_to_surface(kind, samples).max()
    assert deviation <= tolerance * 1.0001
    assert deviation > tolerance / 20  # and not absurdly finer than asked


@pytest.mark.parametrize("tolerance", [0.02, 0.005])
def test_sphere_facets_in_a_scene_meet_the_chordal_tolerance(tolerance):
    radius = 0.4
    scene = box_room([Body(Pos(0, 0, 1) * Sphere(radius), RED, "ball")], size=2,
                     tolerance=tolerance).build()
    tri = scene.vertices[scene.triangles[scene.triangle_material == scene.material_index("red")]]
    assert np.allclose(np.linalg.norm(tri - [0, 0, 1], axis=2), radius, atol=1e-7)
    deviation = radius - np.linalg.norm(tri.mean(axis=1) - [0, 0, 1], axis=1)
    assert tolerance / 20 < deviation.max() <= tolerance * 1.0001


PRIMITIVES = {
    "box": lambda: Box(0.8, 0.5, 0.6),
    "cylinder": lambda: Cylinder(0.3, 0.8),
    "lampshade frustum": lambda: Cone(0.16, 0.09, 0.22),
    "wide frustum": lambda: Cone(0.6, 0.05, 0.5),
    "cone": lambda: Cone(0.3, 0, 0.5),
    "sphere": lambda: Sphere(0.4),
    "small sphere": lambda: Sphere(0.04),
    "hemisphere": lambda: Sphere(0.3, arc_size1=0),
    "torus": lambda: Torus(0.5, 0.15),
    "fat torus": lambda: Torus(0.4, 0.3),
    "half cylinder": lambda: Cylinder(0.3, 0.8, arc_size=180),
    "wedge": lambda: Wedge(1, 1, 1, 0, 0, 0.5, 0.5),
    "pyramid": lambda: pyramid(0.8, 0.6, 0.7),
    "drilled box": lambda: Box(0.8, 0.8, 0.8) - Cylinder(0.2, 1),
}


@pytest.mark.parametrize("name", sorted(PRIMITIVES))
def test_primitives_get_closed_facets_of_the_right_volume(name):
    shape = PRIMITIVES[name]()
    facets = facet_solid(shape, 0.005)
    assert facets is not None, "every build123d primitive is faceted along its own parameter lines"
    vertices, triangles, _ = facets
    check_watertight(vertices, triangles, name)
    v = vertices[triangles]
    volume = np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2])).sum() / 6
    # no facet is farther than the tolerance from the surface: the volumes differ by at most
    # the area times the tolerance; facets are chords, inside convex surfaces
    assert abs(volume - shape.volume) <= shape.area * 0.005
    assert volume <= shape.volume * (1 + 1e-9) or name in ("drilled box", "torus", "fat torus")


@pytest.mark.parametrize("name", sorted(PRIMITIVES))
def test_primitive_patches_meet_the_quality_floor(name):
    body = Body(Pos(0, 0, 1) * Rot(20, 10, 0) * PRIMITIVES[name](), RED, name)
    patches = make_patches(box_room([body], size=2, tolerance=0.01).build())
    red = patches.material == [m.name for m in patches.materials].index("red")
    tri, quad = red & ~patches.is_quad, red & patches.is_quad
    if tri.any():
        # Triangle guarantees 20 degrees in exact arithmetic; allow for rounding
        assert triangle_angles(patches.vertices[patches.corners[tri, :3]]).min() >= 20.0 - 1e-9
    if quad.any():
        assert quad_aspect_ratios(patches.vertices[patches.corners[quad]]).max() <= 4.0


def test_cone_circles_get_matching_points_so_side_facets_are_planar_quads():
    vertices, triangles, face = facet_solid(Cone(0.16, 0.09, 0.22), 0.002)
    side = triangles[face == 0]
    t = vertices[side]
    normals = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    # the side triangles pair up: every normal occurs exactly twice
    _, counts = np.unique(np.round(normals, 9), axis=0, return_counts=True)
    assert set(counts) == {2}
    # both circles carry the same number of points
    z = vertices[np.unique(side), 2]
    assert np.sum(np.isclose(z, 0.11)) == np.sum(np.isclose(z, -0.11))


def test_other_solids_fall_back_to_opencascade_and_stay_closed():
    # a cylinder cut at a slant by build123d itself has an elliptic edge
    shape = Cylinder(0.3, 1) - Pos(0, 0, 0.5) * Rot(30, 0, 0) * Box(1, 1, 0.4)
    assert facet_solid(shape, 0.01) is None
    vertices, triangles, _ = tessellate(shape, 0.01, "slanted")
    check_watertight(vertices, triangles, "slanted")
