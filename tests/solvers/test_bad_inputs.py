"""The solvers' door: what ``solve`` is handed (patches, form factors, names, knobs) is
checked before any work, and each refusal names the culprit."""
import numpy as np
import pytest

import prosim
from prosim import FormFactorError, Material, Patches, SolverError
from prosim.records import FormFactors
from prosim.solvers import solve
from tests.formfactors.cases import unit_cube

LAMP = Material("lamp", reflectance=(0.5, 0.4, 0.3), emission=(1, 2, 3))
GLASS = Material("glass", reflectance=(0.1, 0.1, 0.1), transmittance=(0.8, 0.8, 0.8),
                 emission=(1, 1, 1))


@pytest.fixture(scope="module")
def lit():
    cube = unit_cube(2)
    patches = Patches.from_corners(cube.vertices, cube.corners, np.zeros(cube.n, int), [LAMP])
    return patches, prosim.form_factors(patches, "analytic")


@pytest.fixture(scope="module")
def glass():
    cube = unit_cube(2)
    patches = Patches.from_corners(cube.vertices, cube.corners, np.zeros(cube.n, int), [GLASS])
    return patches, prosim.form_factors(patches, "analytic", back=True)


def damaged(F, matrix=None, back=None):
    return FormFactors(F.matrix if matrix is None else matrix, F.areas, F.method, F.parameters,
                       back=F.back if back is None else back)


def set_entry(i, j, value, which="F"):
    def damage(F):
        m = np.array(F.matrix if which == "F" else F.back)
        m[i, j] = value
        return damaged(F, matrix=m) if which == "F" else damaged(F, back=m)
    return damage


def scaled_row(i, by, which="F"):
    def damage(F):
        m = np.array(F.matrix if which == "F" else F.back)
        m[i] *= by
        return damaged(F, matrix=m) if which == "F" else damaged(F, back=m)
    return damage


# (id, what is handed to solve: a function of (patches, F) -> (args, kwargs), error, match)
CASES = [
    ("patches not Patches", lambda p, F: ((p.areas, F), {}), SolverError, "needs prosim Patches"),
    ("patches None", lambda p, F: ((None, F), {}), SolverError, "got NoneType"),
    ("factors an array", lambda p, F: ((p, F.matrix), {}), SolverError,
     "must be prosim FormFactors, got ndarray"),
    ("factors a dict", lambda p, F: ((p, {"F": F.matrix}), {}), SolverError,
     "must be prosim FormFactors, got dict"),
    ("factors for other patches", lambda p, F: ((unit_cube(1), F), {}), SolverError,
     "for 24 patches, the patches are 6"),
    ("neither factors nor method", lambda p, F: ((p, None, "progressive"), {}), SolverError,
     "give the form factors"),
    ("a solver that needs the matrix, without it", lambda p, F: ((p, None, "jacobi"),
                                                                 {"method": "analytic"}),
     SolverError, "'jacobi' needs the form-factor matrix"),
    ("unknown solver", lambda p, F: ((p, F, "multigrid"), {}), SolverError,
     "unknown solver 'multigrid'; valid solvers: cg, direct"),
    ("solver name misspelt", lambda p, F: ((p, F, "gauss-seidel"), {}), SolverError,
     "unknown solver 'gauss-seidel'"),
    ("solver name not a string", lambda p, F: ((p, F, 3), {}), SolverError, "unknown solver 3"),
    ("unknown knob", lambda p, F: ((p, F, "jacobi"), {"omega": 1.5}), SolverError,
     "solver 'jacobi' has no knob 'omega'"),
    ("knob of another solver", lambda p, F: ((p, F, "jacobi"), {"per_step": 3}), SolverError,
     "has no knob 'per_step'"),
    ("unknown method for rows", lambda p, F: ((p, None, "progressive"), {"method": "magic"}),
     FormFactorError, "unknown form-factor method 'magic'"),
]
DAMAGE = [
    ("F nan", set_entry(3, 7, np.nan), r"F\[3, 7\] is nan"),
    ("F inf", set_entry(0, 1, np.inf), r"F\[0, 1\] is inf"),
    ("F -inf", set_entry(2, 1, -np.inf), r"F\[2, 1\] is -inf"),
    ("F negative", set_entry(4, 1, -0.2), r"F\[4, 1\] is -0.2"),
    ("F slightly negative", set_entry(9, 2, -1e-3), r"F\[9, 2\] is -0.001"),
    ("F last entry nan", set_entry(23, 22, np.nan), r"F\[23, 22\] is nan"),
    ("F a row summing to 2", scaled_row(5, 2.0), r"row 5 of F sums to 2 \(1 rows above"),
    ("F a row summing to 1.3", scaled_row(6, 1.3), r"row 6 of F sums to 1.3"),
    ("F every row doubled", lambda F: damaged(F, matrix=2 * F.matrix), r"\(24 rows above"),
    ("F a huge entry", set_entry(1, 2, 1e300), r"row 1 of F sums to 1e\+300"),
]
BACK_DAMAGE = [
    ("T nan", set_entry(3, 7, np.nan, "T"), r"T\[3, 7\] is nan"),
    ("T negative", set_entry(1, 8, -0.5, "T"), r"T\[1, 8\] is -0.5"),
    ("T a row summing to 3", set_entry(2, 5, 3.0, "T"), r"row 2 of T sums to 3"),
]


@pytest.mark.parametrize("case, handed, error, match", CASES, ids=[c[0] for c in CASES])
def test_what_solve_is_handed_is_checked(lit, case, handed, error, match):
    args, kwargs = handed(*lit)
    with pytest.raises(error, match=match):
        solve(*args, **kwargs)


@pytest.mark.parametrize("case, damage, match", DAMAGE, ids=[c[0] for c in DAMAGE])
@pytest.mark.parametrize("solver", ["direct", "jacobi", "progressive"])
def test_damaged_form_factors_are_refused_by_every_kind_of_solver(lit, case, damage, match,
                                                                  solver):
    patches, F = lit
    with pytest.raises(SolverError, match=match):
        solve(patches, damage(F), solver)


@pytest.mark.parametrize("case, damage, match", BACK_DAMAGE, ids=[c[0] for c in BACK_DAMAGE])
def test_damaged_transmission_factors_are_refused(glass, case, damage, match):
    patches, F = glass
    with pytest.raises(SolverError, match=match):
        solve(patches, damage(F), "direct")


def test_transmitting_patches_without_back_factors_are_refused(glass):
    patches, F = glass
    with pytest.raises(SolverError, match="no back \\(transmission\\) factors"):
        solve(patches, FormFactors(F.matrix, F.areas, F.method, F.parameters), "direct")


def test_nothing_emitting_is_refused(lit):
    patches, F = lit
    dark = Patches.from_corners(patches.vertices, patches.corners, patches.material,
                                [Material("dark", reflectance=(0.5, 0.5, 0.5))])
    with pytest.raises(SolverError, match="nothing emits light"):
        solve(dark, F)


def test_the_doors_hold_many_bad_inputs():
    assert len(CASES) + 3 * len(DAMAGE) + len(BACK_DAMAGE) + 2 >= 40
