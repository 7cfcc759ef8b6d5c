"""Gradients of the radiosity solution (adjoint) against central finite differences."""
import numpy as np
import pytest

import prosim
from prosim.design import float64, radiosity_function
from prosim.testing import unit_cube


@pytest.fixture(scope="module")
def system():
    rng = np.random.default_rng(7)
    patches = unit_cube(3)
    F = prosim.form_factors(patches, "analytic").matrix
    T = rng.random(F.shape)
    T *= 0.3 / T.sum(axis=1, keepdims=True)          # any non-negative T: rows summing to 0.3
    n = patches.n
    emission = rng.random((n, 3)) * (rng.random((n, 1)) < 0.3)
    rho = rng.uniform(0.2, 0.6, (n, 3))
    tau = rng.uniform(0.0, 0.3, (n, 3))
    return F, T, emission, rho, tau


def test_the_solution_is_the_direct_one(system):
    F, T, emission, rho, tau = system
    with float64():
        B = np.asarray(radiosity_function(F, T)(emission, rho, tau))
    for band in range(3):
        K = rho[:, band, None] * F + tau[:, band, None] * T
        assert B[:, band] == pytest.approx(np.linalg.solve(np.eye(len(F)) - K, emission[:, band]),
                                           rel=1e-11, abs=1e-13)


def test_gradients_match_central_differences(system):
    """d/dE, d/drho and d/dtau of a nonlinear scalar of B, along random directions and per
    component, to 1e-5 relative (float64; the differences' own error is about 1e-9)."""
    import jax

    F, T, emission, rho, tau = system
    solve = radiosity_function(F, T)
    rng = np.random.default_rng(11)
    weights = rng.random(emission.shape)

    def scalar(e, r, t):
        b = solve(e, r, t)
        return (weights * b).sum() + 0.1 * (b ** 2).sum()

    with float64():
        grads = jax.grad(scalar, argnums=(0, 1, 2))(emission, rho, tau)
        at = (emission, rho, tau)
        for k, gradient in enumerate(grads):
            gradient = np.asarray(gradient)
            directions = [rng.standard_normal(emission.shape)]
            for index in [(0, 0), (5, 1), (len(F) - 1, 2)]:
                unit = np.zeros(emission.shape)
                unit[index] = 1.0
                directions.append(unit)
            for direction in directions:
                h = 1e-5
                plus, minus = list(at), list(at)
                plus[k] = at[k] + h * direction
                minus[k] = at[k] - h * direction
                numeric = (float(scalar(*plus)) - float(scalar(*minus))) / (2 * h)
                assert float((gradient * direction).sum()) == pytest.approx(numeric, rel=1e-5), k
