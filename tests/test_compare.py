"""``prosim compare``: both sweeps, the Pareto front, the defaults, the files."""
import json

import numpy as np
import pytest

from prosim.compare import compare, form_factor_settings, pareto_front
from prosim.errors import ProsimError
from prosim.formfactors import METHODS
from prosim.quick import quick
from prosim.solvers import SOLVERS


def test_the_pareto_front_holds_exactly_the_points_nothing_beats():
    rng = np.random.default_rng(3)
    seconds, errors = rng.random(200), rng.random(200)
    errors[5] = np.nan
    front = pareto_front(seconds, errors)
    assert not front[5]
    for k in range(200):
        if k == 5:
            continue
        beaten = (seconds <= seconds[k]) & (errors <= errors[k]) & \
            ((seconds < seconds[k]) | (errors < errors[k]))
        assert front[k] == (not beaten.any())
    # along the front, more time buys less error
    order = np.argsort(seconds[front])
    assert np.all(np.diff(errors[front][order]) < 0)
    assert list(pareto_front([1, 2, 3], [3, 1, 2])) == [True, True, False]


@pytest.fixture(scope="module")
def comparison(tmp_path_factory):
    out = tmp_path_factory.mktemp("compare")
    return out, compare("cube_in_cube", out, patch_size=0.5, progress=False)


def test_compare_measures_every_method_and_solver_and_marks_the_defaults(comparison):
    out, result = comparison
    trials = result["trials"]
    methods = [t for t in trials if t.sweep == "form factors" and t.name != "hierarchical"]
    assert {t.name for t in methods} == set(METHODS)
    # each method's own sweep, in registry order
    assert [(t.name, t.knobs) for t in methods] == form_factor_settings(quick())
    assert {t.name for t in trials if t.sweep == "solvers"} == set(SOLVERS)
    for name in METHODS:      # each method's default setting is among those measured
        assert sum(t.default for t in methods if t.name == name) == 1, name
    assert sum(t.default for t in trials if t.sweep == "solvers") == 1
    for sweep in ("form factors", "solvers"):
        group = [t for t in trials if t.sweep == sweep]
        assert list(pareto_front([t.seconds for t in group], [t.rms for t in group])) == \
            [t.front for t in group]
    saved = json.loads((out / "results.json").read_text())
    assert [t["name"] for t in saved["trials"]] == [t.name for t in trials]
    for kept, trial in zip(saved["trials"], trials):    # strict JSON: nan is null
        assert kept["rms"] == pytest.approx(trial.rms) if np.isfinite(trial.rms) \
            else kept["rms"] is None
    assert (out / "pareto.png").stat().st_size > 10_000
    assert "◆" in (out / "table.md").read_text() and "★" in (out / "table.md").read_text()


def test_compare_errors_agree_with_what_is_known_independently(comparison):
    """The inner cube is convex, so nishita's shadows are exact: it must agree with the ray-
    cast reference to within the reference's own error (and its own quadrature), far better
    than a coarse hemicube. The solvers' errors fall with their tolerance, direct's is 0."""
    _, result = comparison
    by = {(t.name, tuple(t.knobs.items())): t for t in result["trials"]}
    own = result["reference"]["own_rms_error"]
    assert 0 < own < 5e-3
    nishita = by[("nishita", (("order", 2),))]
    assert nishita.rms < 3 * own
    assert nishita.rms < by[("hemicube", (("resolution", 8),))].rms / 10
    assert by[("direct", ())].rms == 0
    for name in ("jacobi", "gauss_seidel", "cg"):
        errors = [by[(name, (("tol", tol),))].rms for tol in (1e-2, 1e-4, 1e-8)]
        assert errors[0] > errors[1] > errors[2] and errors[2] < 1e-6, name


def test_compare_measures_hierarchical_radiosity_over_the_same_patches(comparison):
    """The hierarchical family, its patches not split, solves the patch system the
    reference solves, with links: within 3 % RMS of it (measured 1.2 %: the links' 4 x 4
    shadow rays and the cluster links' rule), ten times better than the coarsest hemicube,
    and on the same Pareto front as the form-factor methods."""
    from prosim.compare import HIERARCHICAL_EPS, QUICK_HIERARCHICAL_EPS
    _, result = comparison
    mine = [t for t in result["trials"] if t.name == "hierarchical"]
    assert [t.knobs["eps"] for t in mine] == list(QUICK_HIERARCHICAL_EPS if quick()
                                                  else HIERARCHICAL_EPS)
    coarse = next(t for t in result["trials"] if t.name == "hemicube"
                  and t.knobs == {"resolution": 8})
    for trial in mine:
        assert trial.sweep == "form factors" and "links" in trial.note
        assert trial.rms < 3e-2 and trial.rms < coarse.rms / 10
    group = [t for t in result["trials"] if t.sweep == "form factors"]
    assert list(pareto_front([t.seconds for t in group], [t.rms for t in group])) == \
        [t.front for t in group]


def test_compare_keeps_an_earlier_comparison(comparison):
    out, _ = comparison
    with pytest.raises(ProsimError, match="--force"):
        compare("cube_in_cube", out, patch_size=0.5, progress=False)
