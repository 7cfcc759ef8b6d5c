"""The lessons' check cells: a failure says how far off and which way, never the answer."""
import numpy as np
import pytest

from prosim.testing import check, check_that


def test_check_passes_within_tolerance(capsys):
    check("a value", 0.19982, 0.1998248, rtol=1e-4)
    check("an array", [1.0, 2.0], np.array([1.0, 2.0 + 1e-9]))
    assert capsys.readouterr().out.count("✓") == 2


def test_a_failing_check_gives_direction_and_size_but_not_the_answer():
    with pytest.raises(AssertionError) as failed:
        check("the form factor", 0.2395, 0.199825, rtol=1e-3)
    message = str(failed.value)
    assert "too high" in message and "between 10 % and 100 %" in message
    assert "0.1998" not in message and "0.199825" not in message and "0.0397" not in message
    with pytest.raises(AssertionError, match=r"1 of 3 entries \(worst at index \(2,\)\).*too low, by between 10 % and 100 %"):
        check("steps", [3, 4, 5], [3, 4, 50])
    with pytest.raises(AssertionError, match="between 1e-5 and 1e-4 relative"):
        check("a digit", 1.00002, 1.0, rtol=1e-6)
    with pytest.raises(AssertionError, match="too high, by a factor of 100 or more"):
        check("flux", 1000.0, 3.0)
    with pytest.raises(AssertionError, match="NaN"):
        check("flux", float("nan"), 3.0)
    with pytest.raises(AssertionError, match=r"shape \(2,\)"):
        check("pair", 1.0, [1.0, 2.0])


def test_check_that_gives_its_hint():
    check_that("holds", True, "unused")
    with pytest.raises(AssertionError, match="look at the rows"):
        check_that("rows sum to one", False, "look at the rows")
