"""The API's knobs at the door: every knob of every registered method and solver refuses
values outside what it declares, naming the unit, the knob and the value; and work that
cannot finish is refused before it starts, with the nearest setting that can.

The bad values are made from each knob's own declaration (its ends, its kind), so a new
method or solver is tested by being registered.
"""
import dataclasses
import math
import re

import numpy as np
import pytest

from prosim import FormFactorError, Material, SolverError
from prosim.bounds import Knob, check_knobs
from prosim.errors import MemoryShortError
from prosim.formfactors import METHODS, get_method
from prosim.formfactors.base import MAX_WORK_SECONDS
from prosim.solvers import SOLVERS, get_solver
from prosim.testing import unit_cube


def bad_values(knob: Knob) -> list:
    """Values the knob must refuse."""
    if knob.flag:
        return [2, -1, "yes", None, 0.5, [True]]
    if knob.choices:
        return ["no such choice", knob.choices[0].upper() + "!", 3, None, True, ""]
    out = [math.nan, math.inf, -math.inf, str(knob.lo), None, True, [knob.lo],
           knob.lo - 1, (knob.hi + 1) * 2]
    if knob.integer or knob.even:
        out += [float(knob.lo) + 0.5, float(max(knob.lo, 2))]     # a float is not a count
    if knob.even:
        out.append(int(knob.lo) + 1)
    return out


def cases(registry, make):
    for name, cls in sorted(registry.items()):
        for knob_name, knob in cls.knobs.items():
            for value in bad_values(knob):
                yield pytest.param(make, name, knob_name, value,
                                   id=f"{name}.{knob_name}={value!r}")


CASES = [*cases(METHODS, get_method), *cases(SOLVERS, get_solver)]


def test_there_are_many_bad_knobs():
    assert len(CASES) >= 150


@pytest.mark.parametrize("make, name, knob, value", CASES)
def test_a_bad_knob_is_refused_naming_it(make, name, knob, value):
    error = FormFactorError if make is get_method else SolverError
    with pytest.raises(error) as caught:
        make(name, **{knob: value})
    message = str(caught.value)
    assert message.startswith(f"{name}: {knob} is {value!r}; give "), message


@pytest.mark.parametrize("registry", [METHODS, SOLVERS], ids=["methods", "solvers"])
def test_every_knob_declares_bounds_its_default_keeps(registry):
    for name, cls in registry.items():
        fields = {f.name for f in dataclasses.fields(cls)}
        assert set(cls.knobs) == fields, f"{name}: knobs {set(cls.knobs)} vs fields {fields}"
        cls()                      # its defaults are within its bounds


def test_the_ends_of_a_range_are_accepted():
    for name, cls in METHODS.items():
        for knob_name, knob in cls.knobs.items():
            if knob.lo is None or (knob.integer and not knob.even):
                continue
            for end in (knob.lo, knob.hi):
                value = int(end) if knob.even else float(end)
                if knob.even and value % 2:
                    continue
                assert getattr(get_method(name, **{knob_name: value}), knob_name) == value


def test_a_knob_without_bounds_is_an_error_of_the_unit():
    with pytest.raises(SolverError, match="knob 'speed' declares no bounds"):
        check_knobs("toy", {"speed": 1}, {}, SolverError)


# what solve takes beside the solver's knobs ---------------------------------------------

@pytest.fixture(scope="module")
def cube():
    patches = unit_cube(2, material=Material("lamp", reflectance=(0.5,) * 3, emission=(1,) * 3))
    return patches, get_method("analytic").matrix(patches)


@pytest.mark.parametrize("tol", [0, -1e-6, math.nan, math.inf, 1e-16, 2.0, "1e-6", None, True])
def test_a_bad_tolerance_is_refused(cube, tol):
    import prosim
    with pytest.raises(SolverError, match=rf"solve: tol is {re.escape(repr(tol))}"):
        prosim.solve(*cube, "jacobi", tol=tol)


@pytest.mark.parametrize("steps", [0, -3, 1.5, math.nan, True, "10", None, 10 ** 10])
def test_a_bad_max_steps_is_refused(cube, steps):
    import prosim
    with pytest.raises(SolverError, match=rf"max_steps is {re.escape(repr(steps))}"):
        prosim.solve(*cube, "gauss_seidel", max_steps=steps)


# work that cannot finish -----------------------------------------------------------------

def test_work_beyond_the_limit_is_refused_with_a_setting_that_fits():
    patches = unit_cube(40)                        # 9600 patches
    method = get_method("hemicube", resolution=2048, sample_order=2)
    with pytest.raises(FormFactorError) as caught:
        method.check_work(patches, patches.n)
    message = str(caught.value)
    assert "9600 patches" in message and "rays" in message and "days" in message
    suggestion = message.rsplit(". ", 1)[-1]
    knob, value = suggestion.split(" ")[0].split("=")
    fits = dataclasses.replace(method, **{knob: int(value)})
    assert fits._seconds(fits.work(patches, patches.n)) <= MAX_WORK_SECONDS
    # and the setting twice that does not fit: it is the nearest one
    twice = dataclasses.replace(method, **{knob: 2 * int(value)})
    assert twice._seconds(twice.work(patches, patches.n)) > MAX_WORK_SECONDS


def test_work_no_knob_can_bring_in_asks_for_a_coarser_mesh(monkeypatch):
    patches = unit_cube(4)
    method = get_method("analytic")
    monkeypatch.setattr(type(method), "work_rates", {"pairs": 1e-3})
    with pytest.raises(FormFactorError, match="No setting of its knobs fits: mesh coarser"):
        method.matrix(patches)


def test_a_batch_that_cannot_fit_in_memory_is_refused_before_it_starts():
    patches = unit_cube(2)
    with pytest.raises(MemoryShortError, match="one batch of hemicube's work"):
        get_method("hemicube", resolution=2048, sample_order=16).matrix(patches)


def test_the_work_estimate_counts_what_the_method_casts():
    patches = unit_cube(2)
    for name, knobs in (("hemicube", {"resolution": 8}), ("nusselt", {"points": 4, "rays": 64})):
        method = get_method(name, **knobs)
        counted = method.matrix(patches).cost["rays"]
        estimated = method.work(patches, patches.n)["rays"]
        # every cell or ray is cast (the estimate is what is cast, not what hits)
        assert counted == pytest.approx(estimated), name
    pairs = get_method("analytic").matrix(patches).cost["pairs"]
    assert pairs <= get_method("analytic").work(patches, patches.n)["pairs"]
    assert np.isfinite(pairs)
