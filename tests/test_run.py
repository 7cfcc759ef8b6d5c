"""``prosim run``: every scene end to end, into a folder, never over an earlier run."""
import pytest

from prosim.cli import main
from prosim.errors import ProsimError
from prosim.run import OUTPUTS, run
from prosim.scene.loader import available_scenes


@pytest.mark.parametrize("name", sorted(available_scenes()))
def test_run_finishes_on_every_scene(name, tmp_path):
    result = run(name, tmp_path / name, knobs={"resolution": 16}, progress=False, size=(160, 120))
    for file in OUTPUTS:
        assert (tmp_path / name / file).stat().st_size > 0
    assert result["solution"].converged
    report = (tmp_path / name / "report.md").read_text()
    assert f"{result['solution'].patches.n} patches" in report and "gouraud.png" in report
    assert set(result["stages"]) == {"load", "mesh", "form factors", "solve", "render"}


def test_run_never_overwrites_an_earlier_run(tmp_path, capsys):
    out = tmp_path / "furnace"
    run("furnace", out, knobs={"resolution": 16}, progress=False, size=(80, 60))
    before = (out / "report.md").read_text()
    with pytest.raises(ProsimError, match="already holds a run"):
        run("furnace", out, progress=False)
    assert (out / "report.md").read_text() == before
    # the command line says so, and --force overwrites
    assert main(["run", "furnace", "--out", str(out), "-k", "resolution=16"]) == 2
    assert "already holds a run" in capsys.readouterr().err
    assert main(["run", "furnace", "--out", str(out), "-k", "resolution=16", "--force",
                 "--solver", "jacobi"]) == 0
    assert "`jacobi`" in (out / "report.md").read_text()


def test_run_adaptive_refines_and_shows_the_elements(tmp_path):
    from prosim import Solution

    out = tmp_path / "cube"
    assert main(["run", "cube_in_cube", "--out", str(out), "-k", "resolution=16",
                 "--adaptive", "0.2"]) == 0
    solution = Solution.load(out / "solution.npz")
    report = (out / "report.md").read_text()
    patches = int(report.split(" patches shoot")[0].split()[-1])
    assert solution.patches.n > patches            # the saved solution is the elements'
    assert f"{solution.patches.n} elements receive" in report and "threshold 0.2" in report
    assert "| refine |" in report
    # the light leaving all surfaces is what a plain solve on the patches finds, with a
    # hemicube fine enough not to alias the lamp (at 16 cells its power is 4 % high)
    plain = run("cube_in_cube", tmp_path / "plain", knobs={"resolution": 64}, progress=False,
                size=(80, 60))["solution"]
    assert solution.power() == pytest.approx(plain.power(), rel=0.03)
    # --adaptive alone takes the criterion's default threshold
    rms = tmp_path / "rms"
    assert main(["run", "cube_in_cube", "--out", str(rms), "-k", "resolution=16",
                 "--adaptive", "--criterion", "rms"]) == 0
    report = (rms / "report.md").read_text()
    assert "criterion rms, threshold 0.001" in report
    assert Solution.load(rms / "solution.npz").power() == pytest.approx(plain.power(), rel=0.03)


def test_run_refuses_a_criterion_without_adaptive(tmp_path, capsys):
    assert main(["run", "cube_in_cube", "--out", str(tmp_path / "c"), "--criterion",
                 "rms"]) == 2
    assert "give --adaptive too" in capsys.readouterr().err
    assert not (tmp_path / "c").exists()


def test_run_chooses_the_method_for_an_accuracy_or_a_budget_and_says_so(tmp_path, capsys):
    from prosim.trade import choose

    out = tmp_path / "cube"
    assert main(["run", "cube_in_cube", "--out", str(out), "--patch-size", "0.5",
                 "--accuracy", "0.05"]) == 0
    report = (out / "report.md").read_text()
    assert "(chose " in report and "RMS error <= 0.05" in report
    chosen = report.split("(chose ")[1].split(":")[0]
    assert f"form factors `{chosen.split()[0]}`" in report
    # the choice is choose()'s: the fastest setting whose calibration error was within 0.05
    assert choose(341, accuracy=0.05).error <= 0.05
    assert main(["run", "cube_in_cube", "--out", str(tmp_path / "b"), "--budget", "1e-6"]) == 2
    assert "nothing fits" in capsys.readouterr().err
    assert main(["run", "cube_in_cube", "--out", str(tmp_path / "c"), "--budget", "9",
                 "--method", "hemicube"]) == 2
    assert "without --method" in capsys.readouterr().err


def test_the_solver_may_be_given_more_steps_from_the_command_line(tmp_path, capsys):
    out = tmp_path / "furnace"
    args = ["run", "furnace", "--out", str(out), "-k", "resolution=8", "--solver", "jacobi"]
    assert main([*args, "--max-steps", "2"]) == 2
    assert "but max_steps is 2; raise max_steps (prosim run --max-steps)" in capsys.readouterr().err
    assert not out.exists()
    assert main([*args, "--max-steps", "500"]) == 0
    assert "NOT converged" not in (out / "report.md").read_text()


def test_run_exports_the_solution_in_the_formats_asked_and_lists_them(tmp_path, capsys):
    import pyvista as pv

    out = tmp_path / "furnace"
    assert main(["run", "furnace", "--out", str(out), "-k", "resolution=16",
                 "--export", "glb,vtp"]) == 0
    report = (out / "report.md").read_text()
    for name in ("solution.glb", "solution.vtp"):
        assert (out / name).stat().st_size > 0 and name in report      # with its checksum
    mesh = pv.read(out / "solution.vtp")
    from prosim.records import Solution
    saved = Solution.load(out / "solution.npz")
    assert mesh.n_cells == saved.patches.n
    assert abs(mesh.cell_data["radiosity"] - saved.radiosity).max() == 0.0
    assert main(["run", "furnace", "--out", str(tmp_path / "x"), "--export", "stl"]) == 2
    assert "cannot export to 'stl'" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()
