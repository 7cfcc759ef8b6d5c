"""The registry is the one list of methods: each method's class declares what compare, bench,
trade, tune and the contract tests read of it, and they read it from there, so that adding
a method is its file and its registry line."""
import dataclasses
import math
from typing import ClassVar

import pytest

from prosim import compare, trade
from prosim.bench import formfactors as bench
from prosim.formfactors import METHODS, get_method
from prosim.formfactors.analytic import Analytic
from prosim.formfactors.base import Declared
from tests.formfactors import test_extremes, test_methods, test_rows

NAMES = sorted(METHODS)
SWEEPS = ("compare_settings", "compare_quick_settings", "bench_settings")


def knobs_of(name) -> set[str]:
    return {f.name for f in dataclasses.fields(METHODS[name])}


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("sweep", SWEEPS)
def test_each_sweep_is_settings_of_real_knobs_that_make_valid_methods(name, sweep):
    settings = getattr(METHODS[name], sweep)
    assert isinstance(settings, tuple) and settings
    for knobs in settings:
        assert isinstance(knobs, dict) and set(knobs) <= knobs_of(name), knobs
        get_method(name, **knobs)                 # a knob value out of range raises


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("quick, sweep", [("0", "compare_settings"),
                                          ("1", "compare_quick_settings")])
def test_the_default_is_measured_once_in_its_compare_sweep(name, quick, sweep, monkeypatch):
    monkeypatch.setenv("PROSIM_QUICK", quick)     # the defaults follow it
    default = get_method(name)
    assert sum(get_method(name, **knobs) == default
               for knobs in getattr(METHODS[name], sweep)) == 1


def test_every_registered_method_is_in_every_sweep_in_registry_order():
    for settings in (compare.form_factor_settings(False), compare.form_factor_settings(True),
                     bench.bench_settings()):
        assert list(dict.fromkeys(name for name, _ in settings)) == list(METHODS)


@pytest.mark.parametrize("name", NAMES)
def test_the_trade_knows_its_cost_family_and_has_it_calibrated_on_every_scene(name):
    calibration = trade.load()
    assert METHODS[name].cost_family in calibration["exponents"]
    scenes = {s["scene"] for s in calibration["scenes"]}
    calibrated = [s for s in calibration["settings"] if s["method"] == name]
    assert calibrated, f"{name} has no setting in {trade.CALIBRATION.name}"
    for setting in calibrated:     # measured by compare on every scene
        assert set(setting["seconds"]) == scenes, setting
        assert setting["knobs"] in METHODS[name].compare_settings, setting


@pytest.mark.parametrize("name", NAMES)
def test_the_declared_accuracy_is_complete(name):
    declared = METHODS[name].declared
    assert isinstance(declared, Declared)
    for value in (declared.accurate_error, declared.row_sum_error, declared.back_error):
        assert 0 < value < 1
    assert set(declared.accurate_knobs) <= knobs_of(name)
    get_method(name, **declared.accurate_knobs)
    if declared.sampled_knobs is not None:
        assert declared.sampled_knobs and set(declared.sampled_knobs) <= knobs_of(name)
    for knobs in ({}, declared.sampled_knobs or {}):
        method = get_method(name, **knobs)
        assert isinstance(method.exact_unoccluded, bool)
        error = method.declared_error()
        assert error == 0 if method.exact_unoccluded else 0 < error < 1 and math.isfinite(error)


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("quick", ["0", "1"])
def test_tuning_ranges_bound_integer_knobs_around_their_defaults(name, quick, monkeypatch):
    monkeypatch.setenv("PROSIM_QUICK", quick)
    default = get_method(name)
    for knob, (lo, hi) in METHODS[name].tuning_ranges.items():
        value = getattr(default, knob)            # a real knob, else AttributeError
        assert all(isinstance(v, int) for v in (value, lo, hi)), knob
        assert 1 <= lo <= value <= hi, knob       # tune works in log2 of each knob


def parametrized_methods(module) -> dict[str, list[str]]:
    """The tests of ``module`` parametrized over methods: name -> the methods."""
    found = {}
    for test_name, test in vars(module).items():
        for mark in getattr(test, "pytestmark", []) if test_name.startswith("test_") else ():
            if mark.name == "parametrize" and mark.args[0] in ("name", "method"):
                found[test_name] = list(mark.args[1])
    return found


@pytest.mark.parametrize("module, at_least", [(test_methods, 4), (test_extremes, 4),
                                              (test_rows, 2)],
                         ids=lambda m: getattr(m, "__name__", ""))
def test_every_contract_test_runs_over_every_registered_method(module, at_least):
    exact = [name for name in NAMES if get_method(name).exact_unoccluded]
    found = parametrized_methods(module)
    assert len(found) >= at_least
    for test_name, methods in found.items():
        assert methods == NAMES or methods == exact, test_name


@dataclasses.dataclass(frozen=True)
class Toy(Analytic):
    """A new method's file: here ``analytic`` under another name."""
    name: ClassVar[str] = "toy"


def test_a_new_method_is_one_file_and_one_registry_line(monkeypatch):
    monkeypatch.setitem(METHODS, Toy.name, Toy)
    assert ("toy", {}) in compare.form_factor_settings(False)
    assert ("toy", {}) in compare.form_factor_settings(True)
    assert [knobs for name, knobs in bench.bench_settings() if name == "toy"] == \
        [{}, {"tol": 1e-9}]
    assert trade.cost_family("toy") == "analytic"
    assert "toy" in test_methods.registered() and "toy" in test_extremes.registered()
    assert "toy" in test_extremes.exact_methods()
    assert test_methods.declared("toy") == Analytic.declared
    assert test_extremes.sampled_knobs("toy") is None
    for sweep in SWEEPS:
        test_each_sweep_is_settings_of_real_knobs_that_make_valid_methods("toy", sweep)
    test_the_declared_accuracy_is_complete("toy")
    # until it is calibrated, the trade never offers it, and this file says so
    assert trade.choose(2000, accuracy=0.2, speed=0.3).method != "toy"
    with pytest.raises(AssertionError, match="toy has no setting"):
        test_the_trade_knows_its_cost_family_and_has_it_calibrated_on_every_scene("toy")
