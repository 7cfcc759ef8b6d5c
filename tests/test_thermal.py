"""Radiative heat transfer (prosim.thermal) against the textbook closed forms: a three-surface
enclosure with a re-radiating wall, concentric spheres, a radiation shield between them; the
energy balance; and bad problems named."""
import numpy as np
import pytest
import trimesh

from prosim import Material, Patches, form_factors
from prosim.formfactors import closed_forms as cf
from prosim.thermal import SIGMA, Surface, ThermalError, exchange


def cube():
    """The unit cube's six faces facing in: floor, ceiling and four walls, a patch each."""
    def square(origin, u, v):
        o, u, v = (np.asarray(x, float) for x in (origin, u, v))
        return np.array([o, o + u, o + u + v, o + v])
    faces = [square((0, 0, 0), (1, 0, 0), (0, 1, 0)), square((0, 0, 1), (0, 1, 0), (1, 0, 0)),
             square((0, 0, 0), (0, 0, 1), (1, 0, 0)), square((0, 1, 0), (1, 0, 0), (0, 0, 1)),
             square((0, 0, 0), (0, 1, 0), (0, 0, 1)), square((1, 0, 0), (0, 0, 1), (0, 1, 0))]
    names = ["floor", "ceiling"] + ["walls"] * 4
    materials = {n: Material(n, reflectance=0.5) for n in set(names)}
    patches = Patches.from_polygons(faces, [materials[n] for n in names])
    assert np.allclose(patches.normals @ [0, 0, 1], [1, -1, 0, 0, 0, 0])     # facing in
    return patches


def test_a_re_radiating_wall_between_two_plates_as_the_three_surface_network():
    patches = cube()
    factors = form_factors(patches, "analytic")
    t1, t2, e1, e2 = 800.0, 300.0, 0.8, 0.4
    solved = exchange(patches, factors, [Surface("floor", e1, temperature=t1),
                                         Surface("ceiling", e2, temperature=t2),
                                         Surface("walls", 0.3, heat_flux=0.0)])
    f12 = cf.parallel_rectangles(1, 1, 1)
    f1r = f2r = 1 - f12
    resistance = ((1 - e1) / e1 + 1 / (f12 + 1 / (1 / f1r + 1 / f2r)) + (1 - e2) / e2)
    expected = SIGMA * (t1 ** 4 - t2 ** 4) / resistance
    assert solved.surfaces["floor"]["heat_rate"] == pytest.approx(expected, rel=1e-10)
    assert solved.surfaces["ceiling"]["heat_rate"] == pytest.approx(-expected, rel=1e-10)
    assert abs(solved.surfaces["walls"]["heat_rate"]) < 1e-9 * expected
    assert abs(solved.balance) < 1e-9 * expected
    # the wall floats between the two: sigma T^4 = J there (q = 0, whatever its emissivity)
    walls = solved.temperature[2:]
    assert np.allclose(walls, walls[0]) and t2 < walls[0] < t1


def spheres(radii, subdivisions=2):
    """Concentric icospheres, each a material of its own: the innermost facing out, the
    others facing in, and a radius given twice a shield (its outer face, then its inner)."""
    polygons, materials = [], []
    for k, (radius, outward) in enumerate(radii):
        mesh = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
        faces = mesh.faces if outward else mesh.faces[:, ::-1]
        polygons += list(np.asarray(mesh.vertices)[faces])
        materials += [Material(f"s{k}", reflectance=0.5)] * len(faces)
    return Patches.from_polygons(polygons, materials)


def enclosure_factors(patches, groups):
    """The factors of separate enclosures (lists of materials), nothing between them."""
    matrix = np.zeros((patches.n, patches.n))
    names = np.array([m.name for m in patches.materials])[patches.material]
    for group in groups:
        mine = np.flatnonzero(np.isin(names, group))
        part = Patches.from_corners(patches.vertices, patches.corners[mine],
                                    patches.material[mine], patches.materials)
        matrix[np.ix_(mine, mine)] = form_factors(part, "nishita").matrix
    return matrix


def test_concentric_spheres_as_the_two_surface_closed_form():
    patches = spheres([(0.5, True), (1.0, False)])
    assert patches.n == 2 * 320                   # two icospheres of 320 triangles each
    matrix = enclosure_factors(patches, [["s0", "s1"]])
    t1, t2, e1, e2 = 1000.0, 400.0, 0.6, 0.3
    solved = exchange(patches, matrix, [Surface("s0", e1, temperature=t1),
                                        Surface("s1", e2, temperature=t2)])
    a1, a2 = (solved.surfaces[s]["area"] for s in ("s0", "s1"))
    expected = SIGMA * a1 * (t1 ** 4 - t2 ** 4) / (1 / e1 + a1 / a2 * (1 / e2 - 1))
    # measured: 1.5e-5 (the icospheres' radiosity is not quite uniform, as the closed form
    # takes it), and the balance 6e-5 (nishita's row sums on the outer sphere)
    assert solved.surfaces["s0"]["heat_rate"] == pytest.approx(expected, rel=1e-4)
    assert abs(solved.balance) < 2e-4 * expected


def test_a_radiation_shield_between_spheres_floats_to_the_series_resistance():
    patches = spheres([(0.5, True), (0.75, False), (0.75, True), (1.0, False)])
    # the shield: its inner face (s1, facing in) and outer face (s2, facing out) at one T
    matrix = enclosure_factors(patches, [["s0", "s1"], ["s2", "s3"]])
    t1, t3, e1, e_in, e_out, e3 = 900.0, 300.0, 0.7, 0.1, 0.2, 0.5
    solved = exchange(patches, matrix, [
        Surface("s0", e1, temperature=t1), Surface("s3", e3, temperature=t3),
        Surface("shield", {"s1": e_in, "s2": e_out}, heat_rate=0.0, parts=["s1", "s2"])])
    a1, a_s, a3 = (solved.surfaces[s]["area"] for s in ("s0", "shield", "s3"))
    a_s /= 2                                                  # each face's
    resistance = ((1 - e1) / (e1 * a1) + 1 / a1 + (1 - e_in) / (e_in * a_s)
                  + (1 - e_out) / (e_out * a_s) + 1 / a_s + (1 - e3) / (e3 * a3))
    expected = SIGMA * (t1 ** 4 - t3 ** 4) / resistance
    assert solved.surfaces["s0"]["heat_rate"] == pytest.approx(expected, rel=5e-4)
    assert solved.surfaces["s3"]["heat_rate"] == pytest.approx(-expected, rel=5e-4)
    assert abs(solved.surfaces["shield"]["heat_rate"]) < 1e-9 * expected
    assert t3 < solved.surfaces["shield"]["temperature"] < t1
    shield = solved.temperature[np.isin(patches.material, [1, 2])]
    assert np.ptp(shield) < 1e-9 * shield.max()                # one temperature


def test_bad_problems_are_named():
    patches = cube()
    factors = form_factors(patches, "analytic")
    with pytest.raises(ThermalError, match=r"no surface for the materials \['walls'\]"):
        exchange(patches, factors, [Surface("floor", 0.5, temperature=300),
                                    Surface("ceiling", 0.5, temperature=400)])
    with pytest.raises(ThermalError, match="exactly one of temperature"):
        Surface("floor", 0.5, temperature=300, heat_flux=0)
    with pytest.raises(ThermalError, match=r"emissivity 1.5 .* outside \(0, 1\]"):
        Surface("floor", 1.5, temperature=300)
    with pytest.raises(ThermalError, match="kelvin above 0"):
        Surface("floor", 0.5, temperature=-3)
    with pytest.raises(ThermalError, match="no surface has a temperature"):
        exchange(patches, factors, [Surface(n, 0.5, heat_flux=0.0)
                                    for n in ("floor", "ceiling", "walls")])
    with pytest.raises(ThermalError, match="shape"):
        exchange(patches, np.eye(3), [Surface(n, 0.5, temperature=300.0)
                                      for n in ("floor", "ceiling", "walls")])
    with pytest.raises(ThermalError, match="below 0 K"):
        exchange(patches, factors, [Surface("floor", 0.5, temperature=300.0),
                                    Surface("ceiling", 0.5, heat_flux=-1e6),
                                    Surface("walls", 0.5, heat_flux=0.0)])


def test_black_surfaces_exchange_sigma_t4_times_the_factors():
    patches = cube()
    factors = form_factors(patches, "analytic")
    solved = exchange(patches, factors, [Surface("floor", 1.0, temperature=500.0),
                                         Surface("ceiling", 1.0, temperature=300.0),
                                         Surface("walls", 1.0, temperature=300.0)])
    expected = SIGMA * (500.0 ** 4 - 300.0 ** 4)                 # F_floor->rest = 1, A = 1
    assert solved.surfaces["floor"]["heat_rate"] == pytest.approx(expected, rel=1e-12)
