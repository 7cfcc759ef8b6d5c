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
