"""Progressive refinement with a stored matrix shoots its columns: the system of every other
solver, reciprocal or not; with rows on demand, the shooter hemicube's system (issue 23)."""
import functools

import numpy as np
import pytest

import prosim
from prosim import Material, Patches
from prosim.formfactors import get_method
from prosim.records import FormFactors
from prosim.solvers import SOLVERS, solve
from prosim.solvers.base import make_problem
from prosim.testing import box_faces

DEVICE = [True, False]      # the compiled jax loop on F^T, and numpy on the stored columns


def _random_system(n=24, transmitting=0, seed=0):
    """Patches (squares of unequal areas, one lamp) with random factors that are far from
    reciprocal, rows summing to 0.6 .. 0.95; the first ``transmitting`` patches transmit
    through random back factors (rows of the others zero)."""
    rng = np.random.default_rng(seed)
    areas = rng.uniform(0.2, 3.0, n)
    F = rng.uniform(0, 1, (n, n)) * rng.uniform(0.1, 1, n)[None, :]   # columns unlike rows
    np.fill_diagonal(F, 0)
    F *= rng.uniform(0.6, 0.95, n)[:, None] / F.sum(axis=1)[:, None]
    T = np.zeros((n, n))
    if transmitting:
        T[:transmitting] = rng.uniform(0, 1, (transmitting, n))
        T[:, :transmitting] = 0
        T[:transmitting] *= 0.9 / T[:transmitting].sum(axis=1)[:, None]
    polygons, materials = [], []
    for k, a in enumerate(areas):
        s = np.sqrt(a)
        polygons.append(np.array([[0, 0, 3 * k], [s, 0, 3 * k], [s, s, 3 * k], [0, s, 3 * k]]))
        tau = (0.4, 0.3, 0.2) if k < transmitting else (0, 0, 0)
        materials.append(Material(f"m{k}", reflectance=tuple(rng.uniform(0.2, 0.55, 3)),
                                  transmittance=tau, emission=(1, 2, 3) if k == n - 1 else 0))
    patches = Patches.from_polygons(polygons, materials)
    return patches, FormFactors(F, patches.areas, "random", back=T if transmitting else None)


def _relative(b, reference):
    return float(np.abs(b - reference).max() / np.abs(reference).max())


def _shooter_system(patches, F):
    """The factors the shooter hemicube solves with: F'_ji = A_i F_ij / A_j (and T as it is)."""
    exchange = patches.areas[:, None] * F.matrix
    return FormFactors(exchange.T / patches.areas[:, None], patches.areas, F.method,
                       back=F.back)


@pytest.mark.parametrize("device", DEVICE)
@pytest.mark.parametrize("transmitting", [0, 5])
def test_a_stored_non_reciprocal_matrix_is_shot_to_the_direct_solution(device, transmitting):
    patches, F = _random_system(transmitting=transmitting)
    assert F.reciprocity_error() > 0.5                       # far from reciprocal
    reference = solve(patches, F, "direct").radiosity
    shot = solve(patches, F, "progressive", tol=1e-12, max_steps=100_000, device=device)
    assert shot.converged
    assert _relative(shot.radiosity, reference) < 1e-10
    # the system shooting by reciprocity from the rows would solve is far from it
    other = solve(patches, _shooter_system(patches, F), "direct", check=False).radiosity
    assert _relative(other, reference) > 0.05


@pytest.mark.parametrize("device", DEVICE)
def test_every_state_keeps_the_books_of_the_system_it_shoots(device):
    # B = E + K (B - dB) after every shot, with K = rho F + tau T of the stored matrix: the
    # unshot radiosity dB is what the residual records, and K dB is the residual of B
    patches, F = _random_system(transmitting=4, seed=1)
    problem = make_problem(patches, F)
    solver = SOLVERS["progressive"](shots_per_step=7, device=device)
    state = solver.init(problem)
    rho, tau = patches.reflectance, patches.transmittance
    for _ in range(5):
        state = solver.step(problem, state)
        b, unshot = state["radiosity"], state["residual"]
        shot = b - unshot
        expected = patches.emission + rho * (F.matrix @ shot) + tau * (F.back @ shot)
        assert np.allclose(b, expected, rtol=1e-12, atol=1e-14)
        assert np.allclose(problem.residual(b), rho * (F.matrix @ unshot) +
                           tau * (F.back @ unshot), atol=1e-12)
        assert unshot.min() >= 0


@functools.cache
def _hemicube_case(scene, max_edge):
    """Patches, the hemicube (resolution 16) and its matrix; made once (records are frozen)."""
    patches = prosim.make_patches(prosim.load_scene(scene), max_edge=max_edge)
    method = get_method("hemicube", resolution=16)
    return patches, method, method.matrix(patches)


@pytest.mark.parametrize("device", DEVICE)
@pytest.mark.parametrize("scene, max_edge", [("cube_in_cube", 0.6),     # opaque
                                             ("hollow_pyramid", 0.6)])  # frosted glass: T
def test_hemicube_factors_are_shot_to_what_direct_gives(scene, max_edge, device):
    patches, _, F = _hemicube_case(scene, max_edge)
    assert (F.back is not None) == (scene == "hollow_pyramid")
    assert F.reciprocity_error() > 0.05
    reference = solve(patches, F, "direct").radiosity
    tol = 1e-9
    shot = solve(patches, F, "progressive", tol=tol, max_steps=1_000_000, shots_per_step=50,
                 device=device)
    assert shot.converged
    assert _relative(shot.radiosity, reference) < 100 * tol


def test_rows_on_demand_solve_the_shooter_hemicube_system():
    # no matrix: one hemicube over the shooter gives its row, and reciprocity its column.
    # That is direct on F'_ji = A_i F_ij / A_j, not on the hemicube's matrix
    patches, method, F = _hemicube_case("hollow_pyramid", 0.6)
    on_demand = solve(patches, None, "progressive", method=method, tol=1e-9,
                      max_steps=1_000_000, shots_per_step=50, cached_rows=patches.n)
    assert on_demand.converged
    shooter = solve(patches, _shooter_system(patches, F), "direct", check=False).radiosity
    assert _relative(on_demand.radiosity, shooter) < 1e-7
    gathered = solve(patches, F, "direct").radiosity
    stored = solve(patches, F, "progressive", tol=1e-9, max_steps=1_000_000,
                   shots_per_step=50).radiosity
    assert _relative(on_demand.radiosity, gathered) > 1e-3     # another system
    assert _relative(stored, gathered) < 1e-7                  # the stored matrix's own


def test_both_modes_agree_on_reciprocal_factors():
    # a 1 x 2 x 0.5 box, 3 x 3 patches a face: unequal areas, nothing occluded, so the
    # analytic factors are exact and reciprocal, and a column is its row by reciprocity
    polygons = box_faces(np.zeros(3), np.array([1.0, 2.0, 0.5]), 3, inward=True)
    lamp = Material("lamp", reflectance=(0.2, 0.2, 0.2), emission=(5, 4, 3))
    red = Material("red", reflectance=(0.7, 0.1, 0.1))
    white = Material("white", reflectance=(0.8, 0.8, 0.75))
    materials = [lamp if k == 49 else red if k < 18 else white for k in range(len(polygons))]
    patches = Patches.from_polygons(polygons, materials)
    method = get_method("analytic")
    F = method.matrix(patches)
    assert F.reciprocity_error() < 1e-9
    reference = solve(patches, F, "direct").radiosity
    on_demand = solve(patches, None, "progressive", method=method, tol=1e-11,
                      max_steps=100_000, cached_rows=patches.n).radiosity
    for device in DEVICE:
        stored = solve(patches, F, "progressive", tol=1e-11, max_steps=100_000,
                       device=device).radiosity
        assert _relative(stored, reference) < 1e-9 and _relative(stored, on_demand) < 1e-9


def test_the_step_estimate_of_a_stored_matrix_follows_its_system():
    # a round of n shots of a stored matrix shrinks the unshot light by about the spectral
    # bound of K; the estimate (an upper bound) covers what the solve takes
    patches, F = _random_system(transmitting=5, seed=2)
    problem = make_problem(patches, F)
    solver = SOLVERS["progressive"](shots_per_step=patches.n)
    announced = solver.steps_needed(problem, 1e-9)
    assert np.isclose(announced, np.log(1e-9) / np.log(problem.spectral_bound()))
    solution = solve(patches, F, "progressive", tol=1e-9, max_steps=100_000,
                     shots_per_step=patches.n)
    assert solution.converged and solution.steps <= announced
