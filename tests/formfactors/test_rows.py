"""The grouped-rows contract of every registered method (``FormFactorMethod.rows``): rows as
the matrix has them, summed into groups of columns, from the fronts or the backs; and so
element factors (:mod:`prosim.formfactors.elements`) from any method."""
import numpy as np
import pytest

from prosim import load_scene, make_patches
from prosim.adaptive import substructure
from prosim.errors import FormFactorError
from prosim.formfactors import get_method
from prosim.formfactors.elements import element_factors
from prosim.materials import Material
from prosim.patches.hierarchy import Hierarchy
from prosim.testing import unit_cube
from tests.formfactors.test_methods import declared, registered


@pytest.fixture(scope="module")
def blocked():
    """The cube around a cube: 30 patches, some hidden from others."""
    return unit_cube(2, inner=0.5)


@pytest.mark.parametrize("name", registered())
def test_rows_summed_into_columns_are_the_rows_summed(name, blocked):
    """Summed into groups of patches (the hemicube as it goes, the others after), front and
    back; the plain rows are the matrix's."""
    method = get_method(name)
    rows = np.arange(0, blocked.n, 5)
    columns = np.arange(blocked.n) // 3                 # any grouping of the patches
    F = method.matrix(blocked, back=True)
    for back, full in ((False, F.matrix), (True, F.back)):
        np.testing.assert_allclose(method.rows(blocked, rows, back=back), full[rows],
                                   rtol=1e-12, atol=1e-15)
        summed = method.rows(blocked, rows, columns=columns, back=back)
        expected = np.stack([np.bincount(columns, weights=row) for row in full[rows]])
        assert summed.shape == (len(rows), blocked.n // 3)
        np.testing.assert_allclose(summed, expected, rtol=1e-12, atol=1e-15)


def test_the_back_of_a_sheet_is_the_front_of_its_other_side():
    patches = make_patches(load_scene("hollow_pyramid"), max_edge=0.5)
    sides = np.flatnonzero(patches.twin >= 0)[:3]
    method = get_method("hemicube", resolution=8)
    np.testing.assert_array_equal(method.rows(patches, sides, back=True),
                                  method.rows(patches, patches.twin[sides]))
    np.testing.assert_array_equal(method.back_row(patches, sides[0]),
                                  method.row(patches, patches.twin[sides[0]]))


@pytest.mark.parametrize("rows, columns, problem", [
    ([0, 99], None, "patch index 99 is out of range"),
    ([-1], None, "patch index -1 is out of range"),
    ([0.5], None, "rows must be patch indices"),
    ([0], np.zeros(5, int), r"columns must be one integer >= 0 per patch, \(30,\)"),
    ([0], np.full(30, -1), "columns must be one integer >= 0"),
    ([0], np.zeros(30), "columns must be one integer >= 0"),
])
def test_bad_rows_and_columns_are_clear_errors(blocked, rows, columns, problem):
    with pytest.raises(FormFactorError, match=problem):
        get_method("analytic").rows(blocked, rows, columns=columns)


@pytest.mark.parametrize("name", registered())
def test_element_factors_of_every_method_light_a_furnace_uniformly(name):
    """Elements of a closed box whose every wall emits E = 1 and reflects rho = 0.5 receive
    B = E / (1 - rho) = 2 through their factors to whole patches, whatever the method (up
    to the row sums it declares)."""
    glowing = Material("glow", reflectance=(0.5,) * 3, emission=(1.0,) * 3)
    tree = Hierarchy.of(unit_cube(2, material=glowing)).uniform(1)
    method = get_method(name)
    factors = element_factors(tree, method)
    assert factors.shape == (len(tree.leaves), tree.patches.n)
    result = substructure(tree, method, factors=factors)
    error = 4 * declared(name).row_sum_error + 1e-9
    np.testing.assert_allclose(result.element_solution.radiosity, 2.0, rtol=error)
    np.testing.assert_allclose(result.patch_solution.radiosity, 2.0, rtol=error)
