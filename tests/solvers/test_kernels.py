"""The shared device helpers (the arrays' names, one compilation per static configuration)
and what ``prosim compare`` sweeps for each solver."""
import numpy as np

import prosim
from prosim import Material
from prosim.solvers import SOLVERS
from prosim.solvers.base import COMPARE_TOLERANCES, make_problem
from prosim.solvers.kernels import device_arrays, gather, kernel
from prosim.testing import unit_cube


def test_the_back_matrices_go_to_the_device_only_when_patches_transmit():
    sheets = prosim.make_patches(prosim.load_scene("hollow_pyramid"), max_edge=0.8)
    F = prosim.form_factors(sheets, "hemicube", resolution=8)
    matrices = ("factors", "back", "factors_transposed", "back_transposed")
    device = device_arrays(make_problem(sheets, F), matrices)
    assert set(device) == {"reflectance", "transmittance", "emission", "areas", *matrices}
    assert np.array_equal(np.asarray(device["back_transposed"]), F.back.T)
    opaque = unit_cube(2, material=Material("lamp", reflectance=0.5, emission=1.0))
    device = device_arrays(make_problem(opaque, prosim.form_factors(opaque, "analytic")),
                           matrices)
    assert "back" not in device and "back_transposed" not in device


def test_a_kernel_is_compiled_once_per_static_configuration():
    traced = []

    @kernel("twice")
    def product(device, b, twice):
        traced.append(twice)
        return 2 * gather(device, b) if twice else gather(device, b)

    n = 4
    device = {"reflectance": np.full((n, 3), 0.5), "factors": np.full((n, n), 0.25)}
    b = np.ones((n, 3))
    for _ in range(3):
        assert np.allclose(product(device, b, twice=False), 0.5)
    assert np.allclose(product(device, b, twice=True), 1.0)
    device = {**device, "transmittance": np.full((n, 3), 0.1), "back": np.eye(n)}
    assert np.allclose(product(device, b, twice=False), 0.6)     # K B with T B
    product(device, b, twice=False)
    assert traced == [False, True, False]


def test_each_solver_names_the_tolerances_compare_sweeps():
    for name, cls in SOLVERS.items():
        expected = (None,) if cls.kind == "direct" else COMPARE_TOLERANCES
        assert cls.compare_tolerances == expected, name
