"""Shadows: the direct visibility of the emitters by which ``prosim bench hierarchical``
classes leaves as lit, penumbra or umbra, against closed forms."""
import numpy as np
import pytest

from prosim import Material
from prosim.hierarchical.shadows import direct_visibility, shadow_mesh
from prosim.records import Patches

LAMP = Material("lamp", reflectance=0.0, emission=1.0)
GREY = Material("grey", reflectance=0.5)


def square(x, y, z, half, up=True):
    """A square patch centred at (x, y, z), its normal +z (``up``) or -z."""
    corners = [(x - half, y - half, z), (x + half, y - half, z), (x + half, y + half, z),
               (x - half, y + half, z)]
    return np.array(corners if up else corners[::-1], float)


def test_direct_visibility_lit_umbra_and_half_by_symmetry():
    # a 1 x 1 lamp at z = 1 facing down; a plate over x < 0 at z = 0.5; small floor patches
    # at x = 2 (every segment to the lamp passes the plate's edge), x = -2 (none does) and
    # x = 0, under the edge: a segment to the lamp's point (x_l, y_l) meets z = 0.5 at
    # x_l / 2, so exactly the half x_l < 0 of the lamp is hidden, by symmetry
    plate = np.array([(-3, -3, 0.5), (0, -3, 0.5), (0, 3, 0.5), (-3, 3, 0.5)], float)[::-1]
    polygons = [square(0, 0, 1, 0.5, up=False), plate, square(2, 0, 0, 0.05),
                square(-2, 0, 0, 0.05), square(0, 0, 0, 0.05)]
    patches = Patches.from_polygons(polygons, [LAMP, GREY, GREY, GREY, GREY])
    seen = direct_visibility(patches, patches)
    assert np.isnan(seen[0]) and np.isnan(seen[1])      # the lamp and the plate face away
    assert seen[2] == 1.0
    assert seen[3] == 0.0
    assert seen[4] == pytest.approx(0.5, abs=1e-12)
    mesh = shadow_mesh(patches, patches)
    assert mesh["classes"].tolist() == [-1, -1, 0, 2, 1]     # away, away, lit, umbra, penumbra
    for name in ("lit", "penumbra", "umbra"):
        assert mesh[name] == {"leaves": 1, "median area": pytest.approx(0.01)}


def test_no_emitters_is_nan_everywhere():
    patches = Patches.from_polygons([square(0, 0, 0, 1), square(0, 0, 1, 1, up=False)], GREY)
    assert np.isnan(direct_visibility(patches, patches)).all()
