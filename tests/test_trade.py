"""``prosim.trade``: the setting for a budget or an accuracy, from a calibration."""
import json

import pytest

from prosim.errors import ProsimError
from prosim.formfactors import METHODS
from prosim.trade import CALIBRATION, choose, cost_family, load

CALIBRATED = {
    "speed probe seconds": 0.5,
    "scenes": [{"scene": "a", "patches": 1000}, {"scene": "b", "patches": 2000}],
    "exponents": {"hemicube": 1.0, "analytic": 2.0},
    "settings": [
        {"method": "hemicube", "knobs": {"resolution": 16}, "error": 0.10, "seconds": {"a": 1, "b": 1}},
        {"method": "hemicube", "knobs": {"resolution": 64}, "error": 0.05, "seconds": {"a": 4, "b": 6}},
        {"method": "nishita", "knobs": {"order": 2}, "error": 0.001, "seconds": {"a": 3, "b": 8}},
    ],
}


def test_a_budget_buys_the_most_accurate_setting_predicted_to_fit():
    # at 2000 patches: hemicube 16 takes max(1 * 2, 1 * 1) = 2 s, hemicube 64 max(8, 6) = 8 s,
    # nishita (pairwise, n^2) max(3 * 4, 8 * 1) = 12 s
    assert choose(2000, budget=10, calibration=CALIBRATED, speed=0.5).knobs == {"resolution": 64}
    chosen = choose(2000, budget=12, calibration=CALIBRATED, speed=0.5)
    assert (chosen.method, chosen.seconds, chosen.error) == ("nishita", 12, 0.001)
    assert "within 12 s" in chosen.reason and "a (1000 patches)" in chosen.reason
    # a machine twice as slow as the calibration's doubles every prediction
    assert choose(2000, budget=12, calibration=CALIBRATED, speed=1.0).knobs == {"resolution": 16}


def test_an_accuracy_buys_the_fastest_setting_that_reached_it():
    assert choose(2000, accuracy=0.06, calibration=CALIBRATED, speed=0.5).knobs == {"resolution": 64}
    assert choose(500, accuracy=0.2, calibration=CALIBRATED, speed=0.5).knobs == {"resolution": 16}
    assert choose(2000, accuracy=0.01, calibration=CALIBRATED, speed=0.5).method == "nishita"


def test_what_cannot_be_had_is_a_clear_error():
    with pytest.raises(ProsimError, match="nothing fits 1 s for 2000 patches.*about 2 s.*coarser"):
        choose(2000, budget=1, calibration=CALIBRATED, speed=0.5)
    with pytest.raises(ProsimError, match="no setting reaches an RMS error of 0.0001.*nishita"):
        choose(2000, accuracy=1e-4, calibration=CALIBRATED, speed=0.5)
    with pytest.raises(ProsimError, match="one of them"):
        choose(2000, budget=1, accuracy=0.1, calibration=CALIBRATED, speed=0.5)
    with pytest.raises(ProsimError, match="positive number"):
        choose(2000, budget=-3, calibration=CALIBRATED, speed=0.5)


def test_the_cost_family_is_the_registered_class_s():
    assert [cost_family(name) for name in METHODS] == [cls.cost_family for cls in METHODS.values()]
    with pytest.raises(ProsimError, match="not a registered form-factor method.*hemicube"):
        cost_family("radiance")


def test_settings_of_methods_no_longer_registered_are_skipped():
    gone = {"method": "gone", "knobs": {}, "error": 1e-6, "seconds": {"a": 0.1, "b": 0.1}}
    calibration = {**CALIBRATED, "settings": CALIBRATED["settings"] + [gone]}
    assert choose(2000, accuracy=0.01, calibration=calibration, speed=0.5).method == "nishita"
    with pytest.raises(ProsimError, match="no setting of a registered"):
        choose(2000, accuracy=0.01, calibration={**CALIBRATED, "settings": [gone]}, speed=0.5)


def test_a_family_the_calibration_has_no_exponent_for_is_a_clear_error():
    calibration = {**CALIBRATED, "exponents": {"hemicube": 1.0}}
    with pytest.raises(ProsimError, match="nishita's cost family 'analytic' has no exponent"):
        choose(2000, budget=10, calibration=calibration, speed=0.5)


def test_the_shipped_calibration_covers_every_method_and_its_scenes():
    calibration = load()
    assert {s["method"] for s in calibration["settings"]} == set(METHODS)
    scenes = {s["scene"] for s in calibration["scenes"]}
    for setting in calibration["settings"]:
        assert set(setting["seconds"]) == scenes and setting["error"] > 0
    assert json.loads(CALIBRATION.read_text()) == calibration
