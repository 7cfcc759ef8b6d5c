"""Every solver: the furnace, two patches in closed form, agreement with direct, energy."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import prosim
from prosim import Material, Patches
from prosim.errors import MaterialError
from prosim.records import FormFactors, Solution
from prosim.solvers import SOLVERS, SolverError, solve
from tests.formfactors.cases import facing_rectangles, unit_cube

ALL = sorted(SOLVERS)


def furnace(rho, n=2):
    material = Material("furnace", reflectance=(rho, rho * 0.9, rho * 0.5), emission=(1, 2, 3))
    cube = unit_cube(n)
    patches = Patches.from_corners(cube.vertices, cube.corners, np.zeros(cube.n, int), [material])
    return patches, prosim.form_factors(patches, "analytic")


@pytest.mark.parametrize("rho", [0.0, 0.5, 0.9, 0.99])
@pytest.mark.parametrize("name", ALL)
def test_furnace_gives_e_over_one_minus_rho(name, rho):
    patches, F = furnace(rho)
    exact = np.array([1, 2, 3]) / (1 - np.array([rho, rho * 0.9, rho * 0.5]))
    tol = 1e-9
    solution = solve(patches, F, name, tol=tol, max_steps=200_000)
    assert solution.converged
    # the residual is relative to E; the error in B is at most residual / (1 - rho)
    bound = 1e-9 if name == "direct" else 2 * tol / (1 - rho)
    assert np.abs(solution.radiosity / exact - 1).max() <= bound
    assert len(solution.history["residual"]) == solution.steps + 1


@pytest.mark.parametrize("name", ALL)
def test_furnace_near_rho_one_converges_within_the_announced_steps(name):
    # rho = 0.999: every solver still gets B = E / (1 - rho), in about as many steps as it
    # announced beforehand (progressive shoots a round of the 24 patches a step)
    patches, F = furnace(0.999)
    knobs = {"shots_per_step": patches.n} if name == "progressive" else {}
    tol = 1e-9
    solution = solve(patches, F, name, tol=tol, max_steps=100_000, **knobs)
    exact = np.array([1, 2, 3]) / (1 - np.array([0.999, 0.8991, 0.4995]))
    bound = 1e-9 if name == "direct" else 2 * tol / (1 - 0.999)
    assert solution.converged and np.abs(solution.radiosity / exact - 1).max() <= bound
    if name not in ("direct", "cg"):      # Krylov steps do not follow ln tol / ln rho
        from prosim.solvers.base import make_problem
        announced = SOLVERS[name](**knobs).steps_needed(make_problem(patches, F), tol)
        assert 0.3 * announced <= solution.steps <= 1.01 * announced + 2, (solution.steps, announced)


def test_slow_convergence_is_announced_with_an_estimate():
    patches, F = furnace(0.999)
    with pytest.raises(SolverError, match=r"would need about .* steps"):
        solve(patches, F, "jacobi", tol=1e-9, max_steps=100)
    # direct does not care
    B = solve(patches, F, "direct").radiosity
    assert np.allclose(B, np.array([1, 2, 3]) / (1 - np.array([0.999, 0.8991, 0.4995])), rtol=1e-9)


def test_two_facing_patches_in_closed_form():
    lower, upper = facing_rectangles(1, 1, 1)
    lamp = Material("lamp", reflectance=(0.3, 0.3, 0.3), emission=(1, 1, 1))
    wall = Material("wall", reflectance=(0.6, 0.5, 0.4))
    patches = Patches.from_polygons([lower, upper], [lamp, wall])
    F = prosim.form_factors(patches, "analytic")
    f = F.matrix[0, 1]
    rho1, rho2 = 0.3, np.array([0.6, 0.5, 0.4])
    b1 = 1 / (1 - rho1 * rho2 * f * f)
    b2 = rho2 * f * b1
    for name in ALL:
        B = solve(patches, F, name, tol=1e-12).radiosity
        assert np.allclose(B[0], b1, rtol=1e-10) and np.allclose(B[1], b2, rtol=1e-10), name


def _reciprocal(rng, areas, largest_row):
    """(n, n) random factors with A_i F_ij = A_j F_ji and F_ii = 0, divided by
    max(``largest_row``, their largest row sum): every row sums to at most 1."""
    n = len(areas)
    exchange = rng.uniform(0, 1, (n, n))
    exchange = (exchange + exchange.T) / 2
    np.fill_diagonal(exchange, 0)
    F = exchange / areas[:, None]
    return F / max(largest_row, F.sum(axis=1).max())


@st.composite
def problems(draw):
    """Random well-posed systems: a reciprocal exchange matrix with row sums below 1."""
    n = draw(st.integers(3, 12))
    seed = draw(st.integers(0, 2 ** 31))
    rng = np.random.default_rng(seed)
    areas = rng.uniform(0.2, 2.0, n)
    F = _reciprocal(rng, areas, largest_row=1.0) / rng.uniform(1.0, 1.5)
    rho = rng.uniform(0, 0.95, (n, 3))
    emission = np.zeros((n, 3))
    emission[rng.integers(n)] = rng.uniform(0.5, 2, 3)
    return areas, F, rho, emission


def _patches_for(areas, rho, emission):
    """Unit-ish squares with the given areas (geometry only carries the areas here)."""
    polygons, materials = [], []
    for k, (a, r, e) in enumerate(zip(areas, rho, emission)):
        s = np.sqrt(a)
        polygons.append(np.array([[0, 0, 3 * k], [s, 0, 3 * k], [s, s, 3 * k], [0, s, 3 * k]]))
        materials.append(Material(f"m{k}", reflectance=tuple(r), emission=tuple(e)))
    return Patches.from_polygons(polygons, materials)


@settings(max_examples=25, deadline=None)
@given(problems())
def test_every_solver_agrees_with_direct(problem):
    areas, matrix, rho, emission = problem
    patches = _patches_for(areas, rho, emission)
    F = FormFactors(matrix, patches.areas, "random")
    reference = solve(patches, F, "direct").radiosity
    for name in ALL:
        if name == "direct":
            continue
        B = solve(patches, F, name, tol=1e-10, max_steps=100_000).radiosity
        assert np.allclose(B, reference, rtol=1e-7, atol=1e-9), name
    # shooting from the stored rows in numpy (no device copy) is the same arithmetic
    B = solve(patches, F, "progressive", tol=1e-10, max_steps=100_000, device=False).radiosity
    assert np.allclose(B, reference, rtol=1e-7, atol=1e-9)


@pytest.mark.parametrize("name", ALL)
def test_energy_balance_in_a_closed_room(name):
    # a closed convex room with exact factors: reciprocal, rows summing to 1 (energy is
    # conserved by the equation only then; a hemicube's factors are not reciprocal)
    patches = coloured_cube()
    F = prosim.form_factors(patches, "analytic")
    B = solve(patches, F, name, tol=1e-11, max_steps=100_000).radiosity
    incident = F.matrix @ B                                        # (n, 3)
    absorbed = (patches.areas[:, None] * (1 - patches.reflectance) * incident).sum(axis=0)
    emitted = (patches.areas[:, None] * patches.emission).sum(axis=0)
    assert np.allclose(absorbed, emitted, rtol=1e-8)


def coloured_cube(n=3):
    cube = unit_cube(n)
    lamp = Material("lamp", reflectance=(0.2, 0.2, 0.2), emission=(5, 4, 3))
    red = Material("red", reflectance=(0.7, 0.1, 0.1))
    white = Material("white", reflectance=(0.8, 0.8, 0.75))
    which = np.where(np.arange(cube.n) == 4, 0, np.where(np.arange(cube.n) < n * n, 1, 2))
    return Patches.from_corners(cube.vertices, cube.corners, which, [lamp, red, white])


def test_progressive_is_not_refused_for_a_bound_far_above_what_it_takes(capsys):
    """Its step estimate, n ln(tol) / ln(max rho), is an upper bound: one patch of rho 0.95
    among dark ones makes it thousands of shots, where the solve takes far fewer. It is
    printed, and the solve runs to convergence within a max_steps below it."""
    cube = unit_cube(2)
    lamp = Material("lamp", reflectance=(0.1,) * 3, emission=(1.0,) * 3)
    dark = Material("dark", reflectance=(0.2,) * 3)
    mirror = Material("bright", reflectance=(0.95,) * 3)
    which = np.where(np.arange(cube.n) == 0, 0, np.where(np.arange(cube.n) == 5, 2, 1))
    patches = Patches.from_corners(cube.vertices, cube.corners, which, [lamp, dark, mirror])
    F = prosim.form_factors(patches, "analytic")
    from prosim.solvers.base import make_problem
    bound = SOLVERS["progressive"]().steps_needed(make_problem(patches, F), 1e-6)
    solution = solve(patches, F, "progressive", tol=1e-6, max_steps=int(bound / 4),
                     progress=True)
    assert solution.converged and solution.steps < bound / 4
    assert f"at most about {bound:.3g} steps" in capsys.readouterr().out
    exact = solve(patches, F, "direct").radiosity
    assert np.abs(solution.radiosity - exact).max() <= 1e-5 * exact.max()


def test_progressive_runs_without_a_stored_matrix_and_matches_direct():
    patches = coloured_cube()
    from prosim.formfactors import get_method

    method = get_method("analytic")
    reference = solve(patches, method.matrix(patches), "direct").radiosity
    shooting = solve(patches, None, "progressive", method=method, tol=1e-9, max_steps=50_000,
                     keep_states=True, cached_rows=0)   # no stored rows at all: O(n) memory
    assert np.allclose(shooting.radiosity, reference, rtol=1e-8)
    # the irradiance it gathered from its shots is F B
    assert np.allclose(shooting.irradiance, method.matrix(patches).matrix @ reference, rtol=1e-8)
    unshot = shooting.history["unshot"]
    assert np.all(np.diff(unshot) <= 1e-12)          # it only ever goes down
    assert len(shooting.states) == shooting.steps + 1


def test_shooting_and_gathering_agree_on_reciprocal_factors_with_occlusion():
    # shooting takes F_ji = A_i F_ij / A_j (reciprocity): it solves the same system as the
    # gathering solvers when the factors are reciprocal, as the ray-cast ones are exactly
    patches = prosim.make_patches(prosim.load_scene("cornell_box"), max_edge=0.25)
    F = prosim.form_factors(patches, "raycast", samples=4)
    reference = solve(patches, F, "direct").radiosity
    shooting = solve(patches, F, "progressive", tol=1e-8, max_steps=200_000).radiosity
    assert np.allclose(shooting, reference, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize("wall", [0.0, 0.02])     # a thin sheet, a solid shell
def test_transmission_through_the_hollow_pyramid_lights_the_room(wall):
    patches = prosim.make_patches(prosim.load_scene("hollow_pyramid", wall=wall), max_edge=0.4)
    F = prosim.form_factors(patches, "raycast", samples=4)  # reciprocal: shooting agrees
    names = [m.name for m in patches.materials]
    walls = patches.material == names.index("walls")
    solutions = {name: solve(patches, F, name, tol=1e-9, max_steps=1_000_000) for name in ALL}
    reference = solutions["direct"].radiosity
    assert reference[walls].min() > 0                  # light got out only through the glass
    for name, s in solutions.items():
        assert np.allclose(s.radiosity, reference, rtol=1e-6, atol=1e-9), name
    # without the back factors the room would stay dark: and the solver says what is missing
    with pytest.raises(SolverError, match="back"):
        solve(patches, prosim.form_factors(patches, "hemicube", resolution=16, back=False))


def partitioned_room(rho=0.3, tau=0.4):
    """A 2 x 2 x 2 box split in two by a sheet at x = 0; everything emits, and every patch
    keeps rho + tau = 0.7 of what arrives at it (the sheet: rho on one side, tau through)."""
    import build123d as bd
    from prosim.scene import Body, Environment, Sheet

    walls = Material("walls", reflectance=(0.7, 0.6, 0.5), emission=(1, 1, 1))
    sheet = Material("sheet", reflectance=(rho, rho - 0.1, rho - 0.2), transmittance=(tau,) * 3,
                     emission=(1, 1, 1))
    pane = bd.Face(bd.Wire.make_polygon([(0, -1, 0), (0, 1, 0), (0, 1, 2), (0, -1, 2)], close=True))
    scene = Environment(enclosure=Body(bd.Pos(0, 0, 1) * bd.Box(2, 2, 2), walls, "room"),
                        objects=[Sheet(pane, sheet, "partition")], name="partitioned").build()
    return prosim.make_patches(scene, max_edge=0.5)     # x = 0 is a grid line of the walls


@pytest.mark.parametrize("name", ALL)
def test_furnace_with_transmission_through_a_sheet(name):
    # each half is closed and convex: exact factors see the other half not at all, and every
    # patch's irradiance is B, so B = E / (1 - (rho + tau)) = E / 0.3 ... 0.5 in every band
    patches = partitioned_room()
    F = prosim.form_factors(patches, "raycast", samples=4)
    assert np.abs(F.matrix.sum(axis=1) - 1).max() < 1e-10
    B = solve(patches, F, name, tol=1e-10, max_steps=200_000).radiosity
    exact = 1 / (1 - np.array([0.7, 0.6, 0.5]))
    assert np.abs(B / exact - 1).max() < (1e-9 if name == "direct" else 1e-8)


@pytest.mark.parametrize("name", ALL)
def test_energy_balance_with_transmission(name):
    # emitted = absorbed + what leaves through rows that sum below 1 (sampled visibility):
    # an identity for reciprocal factors, whatever their accuracy; it fails if transmission
    # loses or makes light (T = F of the other side: what arrives at one side leaves the other)
    patches = prosim.make_patches(prosim.load_scene("hollow_pyramid"), max_edge=0.4)
    F = prosim.form_factors(patches, "raycast", samples=4)
    knobs = {"shots_per_step": 100} if name == "progressive" else {}
    B = solve(patches, F, name, tol=1e-12, max_steps=1_000_000, **knobs).radiosity
    arriving = F.matrix @ B                                              # (n, 3)
    a = patches.areas[:, None]
    kept = patches.reflectance + patches.transmittance
    absorbed = (a * (1 - kept) * arriving).sum(axis=0)
    escaped = (a * B * (1 - F.matrix.sum(axis=1))[:, None]).sum(axis=0)
    emitted = (a * patches.emission).sum(axis=0)
    assert np.allclose(absorbed + escaped, emitted, rtol=1e-9)
    assert absorbed.min() > 0.9 * emitted.min()


def test_bad_input_is_named_before_any_work(tmp_path):
    patches, F = furnace(0.5)
    with pytest.raises(SolverError, match="valid solvers"):
        solve(patches, F, "multigrid")
    with pytest.raises(SolverError, match="its knobs"):
        solve(patches, F, "jacobi", omega=1.5)
    with pytest.raises(SolverError, match="tol"):
        solve(patches, F, "jacobi", tol=0)
    with pytest.raises(SolverError, match="matrix"):
        solve(patches, None, "gauss_seidel", method="hemicube")
    dark = Patches.from_corners(patches.vertices, patches.corners, patches.material,
                                [Material("dark", reflectance=(0.5, 0.5, 0.5))])
    with pytest.raises(SolverError, match="emits"):
        solve(dark, F)
    with pytest.raises(MaterialError):
        Material("mirror box", reflectance=(1.0, 1.0, 1.0))  # rho = 1: singular, refused early


def test_solutions_save_and_load_with_their_patches(tmp_path):
    patches, F = furnace(0.5)
    solution = solve(patches, F, "gauss_seidel")
    solution.save(tmp_path / "B.npz")
    loaded = Solution.load(tmp_path / "B.npz")
    assert np.array_equal(loaded.radiosity, solution.radiosity)
    assert loaded.solver == "gauss_seidel" and loaded.steps == solution.steps
    assert np.array_equal(loaded.patches.corners, patches.corners)
    assert loaded.patches.materials == patches.materials
    # a sheet's sides keep their pairing
    sheets = partitioned_room()
    solve(sheets, prosim.form_factors(sheets, "raycast", samples=1), "direct").save(tmp_path / "S")
    assert np.array_equal(Solution.load(tmp_path / "S.npz").patches.twin, sheets.twin)


def test_float32_factors_are_solved_in_float64_without_loss():
    patches, F = furnace(0.9)
    single = FormFactors(F.matrix.astype(np.float32), F.areas, "analytic (float32)")
    assert single.matrix.dtype == np.float64          # the record keeps float64
    for name in ALL:
        B = solve(patches, single, name, tol=1e-9, max_steps=200_000).radiosity
        assert np.all(np.isfinite(B))
        # float32 rounding of F (~6e-8) is amplified by at most 1 / (1 - rho) = 10
        assert np.allclose(B, solve(patches, F, "direct").radiosity, rtol=2e-5), name


def test_reflectance_plus_transmittance_near_one_stays_finite_and_honest():
    patches = prosim.make_patches(prosim.load_scene("hollow_pyramid"), max_edge=0.5)
    names = [m.name for m in patches.materials]
    nearly = Material("nearly lossless glass", reflectance=(0.5, 0.5, 0.5),
                      transmittance=(0.499, 0.499, 0.499))
    materials = [nearly if m.name == "frosted glass" else m for m in patches.materials]
    glassy = Patches.from_corners(patches.vertices, patches.corners, patches.material, materials,
                                  patches.source_face, patches.region, twin=patches.twin)
    F = prosim.form_factors(glassy, "raycast", samples=4)
    B = solve(glassy, F, "direct").radiosity
    assert np.all(np.isfinite(B)) and B.min() >= 0
    glass = glassy.material == names.index("frosted glass")
    # the cavity's light gets out almost without loss: the glass glows brighter than the room
    assert B[glass].mean() > B[glassy.material == names.index("walls")].mean()
    # an iterative solver says how long it would take instead of stopping early
    with pytest.raises(SolverError, match="would need about"):
        solve(glassy, F, "jacobi", tol=1e-12, max_steps=50)


def test_progressive_without_a_matrix_sends_light_through_sheets():
    from prosim.formfactors import get_method

    patches = prosim.make_patches(prosim.load_scene("hollow_pyramid"), max_edge=0.5)
    method = get_method("raycast", samples=4)
    reference = solve(patches, method.matrix(patches), "direct").radiosity
    # each row once (the back rows of the sheet's sides are their twins' rows)
    shooting = solve(patches, None, "progressive", method=method, tol=1e-9, max_steps=100_000,
                     cached_rows=patches.n)
    assert np.allclose(shooting.radiosity, reference, rtol=1e-7, atol=1e-10)


def _random_factors(n, rho, seed=0):
    rng = np.random.default_rng(seed)
    areas = rng.uniform(0.5, 1.5, n)
    F = _reciprocal(rng, areas, largest_row=0.0)       # the fullest row sums to 1
    emission = np.zeros((n, 3))
    emission[0] = 1
    patches = _patches_for(areas, np.full((n, 3), rho), emission)
    return patches, FormFactors(F, patches.areas, "random")


def test_auto_picks_by_memory_size_and_convergence():
    from prosim.solvers import DIRECT_LIMIT, choose
    from prosim.solvers.base import make_problem

    patches, F = furnace(0.5)
    solution = solve(patches, F, "auto")
    assert solution.solver == "direct" and "exact" in solution.parameters["auto"]
    assert solve(patches, None, "auto", method="analytic").solver == "progressive"

    n = DIRECT_LIMIT + 1
    plenty = 10 * 8 * n * n
    fast = make_problem(*_random_factors(n, 0.5))
    slow = make_problem(*_random_factors(n, 0.99))
    assert choose(fast, plenty)[0] == "jacobi"
    assert choose(slow, plenty)[0] == "cg"            # spectral bound 0.99 > SLOW_BOUND
    name, knobs, why = choose(fast, 8 * n * n)          # no room for a copy of F
    assert name == "progressive" and knobs == {"device": False} and "memory" in why
    small = make_problem(patches, F)
    assert choose(small, 8 * patches.n ** 2)[0] != "direct"   # no room for LU's copy either


@pytest.mark.parametrize("name", ALL)
def test_furnace_at_rho_0_9999_a_correct_value_or_a_clear_estimate(name):
    # the Krylov and direct solvers get B = E / (1 - rho) outright; the stationary ones would
    # need ~1e5 steps (they do get it then: 8-34 s here, too slow for the suite) and say so
    patches, F = furnace(0.9999)
    exact = np.array([1, 2, 3]) / (1 - np.array([0.9999, 0.9999 * 0.9, 0.9999 * 0.5]))
    if name in ("direct", "cg"):
        solution = solve(patches, F, name, tol=1e-9)
        assert solution.converged and np.abs(solution.radiosity / exact - 1).max() <= 1e-9
    elif SOLVERS[name].estimate_is_bound:     # progressive: its bound is told, not enforced
        solution = solve(patches, F, name, tol=1e-9, max_steps=1000)
        assert not solution.converged and solution.steps == 1000
    else:
        with pytest.raises(SolverError, match=r"would need about .* steps"):
            solve(patches, F, name, tol=1e-9, max_steps=1000)


def test_jacobi_records_the_residual_of_the_radiosity_it_returns():
    patches = coloured_cube()
    F = prosim.form_factors(patches, "analytic")
    run = solve(patches, F, "jacobi", tol=1e-8, keep_states=True)
    K = patches.reflectance[:, None, :] * F.matrix[:, :, None]          # (n, n, 3)
    scale = patches.emission.sum(axis=0).max()
    for state, recorded in zip(run.states, run.history["residual"]):
        true = patches.emission + np.einsum("ijb,jb->ib", K, state) - state
        assert recorded == pytest.approx((np.abs(true).sum(axis=0) / scale).max(), rel=1e-6,
                                         abs=1e-15)


def _cg_steps(S, rhs, M, residual_of, tol):
    """Steps of (preconditioned) CG on S x = rhs, preconditioner diag(M), until
    residual_of(x) <= tol (numpy, the textbook algorithm: a second implementation)."""
    x = np.zeros_like(rhs)
    r = rhs - S @ x
    z = r / M
    p, rz = z, r @ z
    for step in range(1, 1000):
        q = S @ p
        alpha = rz / (p @ q)
        x, r = x + alpha * p, r - alpha * q
        if residual_of(x) <= tol:
            return step
        z = r / M
        p, rz = z + (r @ z) / rz * p, r @ z
    raise AssertionError("CG did not converge")


def test_cg_is_preconditioned_by_the_diagonal_so_unequal_areas_cost_nothing():
    # the unit box with four faces cut 16 x 16 and two 2 x 2: areas 64-fold apart. Plain CG
    # on S = diag(A / rho) - A F feels that (condition 525); divided by S's diagonal it sees
    # the spectrum of I - rho F (condition 7.9)
    from prosim.testing import box_faces

    fine, coarse = box_faces(np.zeros(3), np.ones(3), 16, True), \
        box_faces(np.zeros(3), np.ones(3), 2, True)
    wall, lamp = Material("wall", reflectance=0.9), Material("lamp", reflectance=0.5, emission=1.0)
    polygons = fine[:4 * 256] + coarse[4 * 4:]          # faces -x, +x, -y, +y; then -z, +z
    lit = Patches.from_polygons(polygons, [wall] * (len(polygons) - 4) + [lamp] * 4)
    F = prosim.form_factors(lit, "analytic")            # a convex box: exact and reciprocal
    run = solve(lit, F, "cg", tol=1e-9, nonsymmetric="error")
    assert np.allclose(run.radiosity, solve(lit, F, "direct").radiosity, rtol=1e-7)

    A, rho, E = lit.areas, lit.reflectance[:, 0], lit.emission[:, 0]     # bands are alike
    S = np.diag(A / rho) - A[:, None] * F.matrix
    relative = lambda b: np.abs(E + rho * (F.matrix @ b) - b).sum() / E.sum()
    preconditioned = _cg_steps(S, A / rho * E, A / rho, relative, 1e-9)
    plain = _cg_steps(S, A / rho * E, np.ones(lit.n), relative, 1e-9)
    assert abs(run.steps - preconditioned) <= 1 and plain >= 1.5 * run.steps


def _with_matrix(F, matrix):
    return FormFactors(matrix, F.areas, F.method, F.parameters, back=F.back)


@pytest.mark.parametrize("damage, problem", [
    (lambda m: m.__setitem__((3, 7), np.nan), r"F\[3, 7\] is nan"),
    (lambda m: m.__setitem__((5, 2), np.inf), r"F\[5, 2\] is inf"),
    (lambda m: m.__setitem__((4, 1), -0.2), r"F\[4, 1\] is -0.2"),
    (lambda m: m.__imul__(2.0), r"row \d+ of F sums to 2 \(24 rows above 1.25\)"),
    (lambda m: m[6].__imul__(1.3), r"row 6 of F sums to 1.3 \(1 rows above"),
])
@pytest.mark.parametrize("name", ["direct", "jacobi"])
def test_form_factors_that_cannot_be_are_refused_before_solving(damage, problem, name):
    """NaN, negative, or rows summing past 1: B = E or -5e15 once came back without a word."""
    patches, F = furnace(0.5)
    matrix = np.array(F.matrix)
    damage(matrix)
    with pytest.raises(SolverError, match=problem):
        solve(patches, _with_matrix(F, matrix), name)


def test_unchecked_factors_are_solved_as_they_are():
    patches, F = furnace(0.5)
    matrix = np.array(F.matrix)
    matrix[6] *= 1.3                   # physically impossible, and asked for on purpose
    solution = solve(patches, _with_matrix(F, matrix), "direct", check=False)
    assert solution.radiosity[6, 0] > solve(patches, F, "direct").radiosity[6, 0]


@pytest.mark.parametrize("name", sorted(prosim.formfactors.METHODS))
def test_the_row_check_passes_every_method_that_sees_occlusion_and_stops_one_blind_to_it(name):
    """At the cheapest setting prosim compare sweeps, on a scene where a cube blocks: the
    methods that see occlusion keep their rows within MAX_ROW_SUM, analytic does
    not (light through the cube)."""
    from prosim.formfactors import METHODS
    from prosim.solvers.base import MAX_ROW_SUM

    patches = prosim.make_patches(prosim.load_scene("cube_in_cube"), max_edge=0.5)
    F = prosim.form_factors(patches, name, **METHODS[name].compare_quick_settings[0])
    if METHODS[name].handles_occlusion:
        assert F.row_sums().max() <= MAX_ROW_SUM
        solve(patches, F, "direct")
    else:
        assert F.row_sums().max() > MAX_ROW_SUM
        with pytest.raises(SolverError, match="ignores occlusion"):
            solve(patches, F, "direct")


def test_form_factors_are_checked_once_however_often_they_are_solved(monkeypatch):
    import prosim.solvers.base as base

    patches, F = furnace(0.5)
    calls = []
    monkeypatch.setattr(base, "check_factors", lambda *a: calls.append(a[1:]))
    for _ in range(3):
        solve(patches, F, "direct")
    assert calls == [()]
    solve(patches, _with_matrix(F, F.matrix), "direct")         # other factors: checked
    assert len(calls) == 2
