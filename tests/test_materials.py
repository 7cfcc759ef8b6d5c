import math

import pytest

from prosim import Material, MaterialError


def test_valid_material_keeps_bands():
    m = Material("m", reflectance=(0.1, 0.2, 0.3), emission=2, transmittance=(0.5, 0.5, 0.5))
    assert m.reflectance == (0.1, 0.2, 0.3)
    assert m.emission == (2.0, 2.0, 2.0)
    assert m.is_emitter and m.is_transparent


@pytest.mark.parametrize("kwargs, words", [
    (dict(reflectance=(0.6, 0.5, 0.5), transmittance=(0.4, 0, 0)), "reflectance + transmittance in red"),
    (dict(reflectance=(0.5, -0.1, 0.5)), "reflectance green is -0.1"),
    (dict(emission=(1, 1, math.nan)), "emission blue is nan"),
    (dict(emission=(1, math.inf, 1)), "emission green is inf"),
    (dict(reflectance=(0.5, 0.5)), "one value per band"),
    (dict(reflectance="bright"), "three numbers"),
    (dict(reflectance=(1.0, 0.5, 0.5)), "must be < 1"),
])
def test_bad_materials_name_the_problem(kwargs, words):
    with pytest.raises(MaterialError) as info:
        Material("paint", **kwargs)
    assert "'paint'" in str(info.value) and words in str(info.value)


def test_patches_take_new_materials_by_name_and_refuse_unknown_ones():
    import numpy as np
    import pytest

    import prosim
    from prosim.errors import MaterialError
    from prosim.testing import unit_cube

    cube = unit_cube(2)
    red = prosim.Material("grey", reflectance=(0.8, 0.1, 0.1))
    repainted = cube.with_materials({"grey": red})
    assert np.allclose(repainted.reflectance, [0.8, 0.1, 0.1])
    assert np.allclose(cube.reflectance, 0.5)                  # the original is kept
    assert repainted.corners is cube.corners                   # no new mesh
    with pytest.raises(MaterialError, match="no material 'gray'.*'grey'"):
        cube.with_materials({"gray": red})
    with pytest.raises(MaterialError, match="give a prosim.Material"):
        cube.with_materials({"grey": 0.7})
