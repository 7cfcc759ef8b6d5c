"""Hierarchical radiosity through the public API and the CLI (issue 26): ``prosim.solve(
patches, None, "hierarchical", eps=...)`` and ``prosim run SCENE --hierarchical [EPS]``."""
import numpy as np
import pytest

import prosim
from prosim import Solution
from prosim.cli import main
from prosim.errors import ProsimError, SolverError
from prosim.hierarchical import solve as solve_hierarchical

from .test_hierarchical import lit_cube


def test_prosim_solve_runs_hierarchical_radiosity_on_its_leaves():
    p = lit_cube(4, inner=0.4)
    s = prosim.solve(p, None, "hierarchical", eps=1e-3, tol=1e-7)
    full = solve_hierarchical(p, eps=1e-3, tol=1e-7)
    assert s.solver == "hierarchical" and s.parameters["eps"] == 1e-3
    assert s.patches.n == full.figures["leaves"] >= p.n
    assert np.allclose(s.radiosity, full.solution.radiosity)
    # the leaves' power is the patches' (area means), and the nishita solve's within 3 %
    reference = prosim.solve(p, prosim.form_factors(p, "nishita"), "direct")
    assert s.power() == pytest.approx(reference.power(), rel=3e-2)


def test_prosim_solve_hierarchical_refuses_factors_and_unknown_knobs():
    p = lit_cube(2)
    with pytest.raises(SolverError, match="without form factors"):
        prosim.solve(p, prosim.form_factors(p, "analytic"), "hierarchical")
    with pytest.raises(SolverError, match=r"no knobs \['resolution'\].*'eps'"):
        prosim.solve(p, None, "hierarchical", resolution=64)


def test_run_hierarchical_writes_the_leaves_and_its_figures(tmp_path, capsys):
    out = tmp_path / "cube"
    assert main(["run", "cube_in_cube", "--out", str(out), "--hierarchical", "1e-3"]) == 0
    printed = capsys.readouterr().out
    assert "hierarchical pass 1:" in printed
    solution = Solution.load(out / "solution.npz")
    report = (out / "report.md").read_text()
    assert solution.solver == "hierarchical"
    assert f"{solution.patches.n} leaves (hierarchical radiosity, eps 0.001" in report
    assert "links (" in report and "with clusters" in report and "| hierarchical |" in report
    for name in ("gouraud.png", "flat_wireframe.png", "convergence.png"):
        assert (out / name).stat().st_size > 1000
    # the light leaving all surfaces is what a plain solve on exact-shadow factors finds
    patches = prosim.make_patches(prosim.load_scene("cube_in_cube"))
    plain = prosim.solve(patches, prosim.form_factors(patches, "nishita"), "direct")
    assert solution.power() == pytest.approx(plain.power(), rel=3e-2)


@pytest.mark.parametrize("extra, named", [
    (["--adaptive"], "adaptive"), (["--budget", "10"], "budget"),
    (["--solver", "jacobi"], "solver"), (["-k", "resolution=16"], "knobs")])
def test_run_hierarchical_refuses_what_it_does_not_use(tmp_path, capsys, extra, named):
    code = main(["run", "cube_in_cube", "--out", str(tmp_path / "x"), "--hierarchical",
                 *extra])
    assert code == 2
    assert named in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


@pytest.mark.parametrize("eps", ["0", "2", "nan"])
def test_run_hierarchical_refuses_a_bad_eps(tmp_path, capsys, eps):
    assert main(["run", "cube_in_cube", "--out", str(tmp_path / "x"), "--hierarchical",
                 eps]) == 2
    err = capsys.readouterr().err
    assert "eps" in err or "--hierarchical is nan" in err
    assert not (tmp_path / "x").exists()


def test_run_api_refuses_hierarchical_with_adaptive(tmp_path):
    from prosim.run import run
    with pytest.raises(ProsimError, match="adaptive"):
        run("cube_in_cube", tmp_path / "x", hierarchical=1e-3, adaptive=0.1, progress=False)
