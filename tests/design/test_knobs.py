"""nlopt on the speed/accuracy trade: the fastest nusselt knobs within an error bound."""
import pytest

import prosim
from prosim.design.knobs import tune
from prosim.design.lighting import DesignError
from prosim.photometry import luminance_error
from prosim.solvers import exact_solution


@pytest.fixture(scope="module")
def calibration():
    patches = prosim.make_patches(prosim.load_scene("cube_in_cube"), max_edge=0.5)
    return patches, exact_solution(patches, prosim.form_factors(patches, "raycast", samples=16,
                                                              seed=101))


def test_the_tuned_knobs_meet_the_bound_and_are_the_fastest_that_did(calibration):
    patches, reference = calibration
    tuned = tune(patches, reference, error_bound=0.06, max_evaluations=20)
    assert 1 <= tuned.evaluations <= 20 and tuned.error <= 0.06
    assert int(tuned.knobs["points"] ** 0.5) ** 2 == tuned.knobs["points"]   # a square rule
    # measured again, independently: the same error (the methods are seeded), within bound
    again = prosim.form_factors(patches, "nusselt", **tuned.knobs)
    assert luminance_error(exact_solution(patches, again).radiosity, reference)[0] == \
        pytest.approx(tuned.error, rel=1e-12)
    assert all(seconds >= tuned.seconds for _, seconds, error in tuned.measured if error <= 0.06)
    # the cheapest settings tried fall short: the bound is what costs the time
    assert any(error > 0.06 for _, _, error in tuned.measured)


def test_a_method_without_tuning_ranges_needs_them_given(calibration):
    patches, reference = calibration
    with pytest.raises(DesignError, match="analytic declares no tuning_ranges"):
        tune(patches, reference, "analytic")


def test_a_bound_no_setting_meets_is_a_clear_error(calibration):
    patches, reference = calibration
    with pytest.raises(DesignError, match="no nusselt setting measured reaches"):
        tune(patches, reference, ranges={"points": (1, 4), "rays": (64, 128)},
             error_bound=1e-6, max_evaluations=6)
