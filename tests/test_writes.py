"""What the commands write: the file named is the file written, nothing is overwritten
without --force, one run at a time writes into a folder, a failed run removes what it made,
and an interrupted one (SIGINT, SIGTERM, SIGKILL) leaves the earlier run's files whole."""
import os
import signal
import subprocess
import sys
import time

import pytest

from prosim import FormFactors, Solution
from prosim.cli import main
from prosim.errors import FormFactorError, MeshError, ProsimError, SceneError, SolverError
from prosim.files import LOCK, PART, checksum
from prosim.run import OUTPUTS, run

SMALL = ["-k", "resolution=8", "--patch-size", "0.5"]


def test_formfactors_writes_the_file_it_names_and_never_over_an_earlier_one(
        tmp_path, capsys):
    out = tmp_path / "F"
    assert main(["formfactors", "furnace", "-o", str(out), *SMALL]) == 0
    assert f"wrote {out}.npz" in capsys.readouterr().out and not out.exists()
    first = checksum(f"{out}.npz")
    for name in (str(out), f"{out}.npz"):          # either spelling names the same file
        assert main(["formfactors", "furnace", "-o", name, *SMALL]) == 2
        assert f"{out}.npz exists" in capsys.readouterr().err
    assert checksum(f"{out}.npz") == first
    assert main(["formfactors", "furnace", "-o", str(out), "--patch-size", "0.5", "--force",
                 "--method", "analytic"]) == 0
    assert FormFactors.load(f"{out}.npz").method == "analytic"


def test_preview_never_overwrites_a_picture_without_force(tmp_path, capsys):
    out = tmp_path / "p.png"
    out.write_bytes(b"my own picture")
    assert main(["preview", "furnace", "-o", str(out), "--width", "64", "--height", "48"]) == 2
    assert "p.png exists" in capsys.readouterr().err and out.read_bytes() == b"my own picture"
    assert main(["preview", "furnace", "-o", str(out), "--width", "64", "--height", "48",
                 "--force"]) == 0
    assert out.read_bytes()[:4] == b"\x89PNG"


def test_a_second_run_into_a_folder_being_written_is_refused(tmp_path):
    out = tmp_path / "busy"
    out.mkdir()
    holder = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        (out / LOCK).write_text(str(holder.pid))
        with pytest.raises(ProsimError, match=rf"another run \(pid {holder.pid}\)"):
            run("furnace", out, knobs={"resolution": 8}, progress=False)
        assert sorted(p.name for p in out.iterdir()) == [LOCK]
    finally:
        holder.kill()
        holder.wait()


def test_a_failed_run_removes_what_it_made_and_nothing_else(tmp_path):
    fresh = tmp_path / "fresh"
    with pytest.raises(SceneError, match="no_such_size"):     # fails inside the run
        run("furnace", fresh, params={"no_such_size": 1}, knobs={"resolution": 8},
            progress=False)
    assert not fresh.exists()
    earlier = tmp_path / "earlier"
    run("furnace", earlier, knobs={"resolution": 8}, progress=False, size=(64, 48))
    (earlier / "notes.txt").write_text("mine")
    sums = {name: checksum(earlier / name) for name in OUTPUTS}
    with pytest.raises(SolverError, match="raise max_steps"):    # after the form factors
        run("furnace", earlier, solver="jacobi", max_steps=1, force=True, progress=False,
            knobs={"resolution": 8})
    assert {name: checksum(earlier / name) for name in OUTPUTS} == sums
    assert sorted(p.name for p in earlier.iterdir()) == sorted([*OUTPUTS, "notes.txt"])


@pytest.mark.parametrize("given, error, problem", [
    ({"solver": "no_such_solver"}, SolverError, "unknown solver 'no_such_solver'"),
    ({"method": "no_such_method"}, FormFactorError, "unknown form-factor method"),
    ({"knobs": {"resolution": 3}}, FormFactorError, "resolution is 3"),
    ({"criterion": "mean"}, MeshError, "criterion is 'mean'"),
])
def test_names_and_knobs_are_checked_before_any_work(tmp_path, given, error, problem):
    with pytest.raises(error, match=problem):
        run("no_such_scene", tmp_path / "out", progress=False, **given)   # not loaded
    assert not (tmp_path / "out").exists()


def _run_and_signal(out, signum):
    """``prosim run furnace --force`` into ``out``, sent ``signum`` as soon as its first
    output is being written (the render stage); returns its exit status."""
    env = {**os.environ, "PROSIM_QUICK": "1"}
    process = subprocess.Popen([sys.executable, "-m", "prosim.cli", "run", "furnace", "--out",
                                str(out), "--force", "--solver", "jacobi", *SMALL],
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=env)
    deadline = time.monotonic() + 120
    while not any(PART in p.name for p in out.iterdir()):
        assert process.poll() is None, "the run ended before it wrote anything"
        assert time.monotonic() < deadline
        time.sleep(0.005)
    process.send_signal(signum)
    process.wait(60)
    return process.returncode, process.stderr.read().decode()


@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupted_run_stops_at_once_and_leaves_the_earlier_run_whole(
        tmp_path, signum, status):
    out = tmp_path / "furnace"
    run("furnace", out, knobs={"resolution": 8}, patch_size=0.5, progress=False, size=(64, 48))
    sums = {name: checksum(out / name) for name in OUTPUTS}
    code, err = _run_and_signal(out, signum)
    assert code == status, err
    assert "files written before are as they were" in err
    assert {name: checksum(out / name) for name in OUTPUTS} == sums
    assert sorted(p.name for p in out.iterdir()) == sorted(OUTPUTS)     # no part, no lock
    Solution.load(out / "solution.npz")             # and it is its report's


def test_a_killed_run_leaves_files_that_are_whole_and_a_claim_the_next_run_takes(tmp_path):
    out = tmp_path / "furnace"
    run("furnace", out, knobs={"resolution": 8}, patch_size=0.5, progress=False, size=(64, 48))
    sums = {name: checksum(out / name) for name in OUTPUTS}
    code, _ = _run_and_signal(out, signal.SIGKILL)
    assert code == -signal.SIGKILL
    # killed before it replaced anything: the earlier run is whole, its report its own
    assert {name: checksum(out / name) for name in OUTPUTS} == sums
    Solution.load(out / "solution.npz")
    # the dead run's claim and parts are left; the next run takes the claim over
    assert (out / LOCK).exists()
    run("furnace", out, knobs={"resolution": 8}, patch_size=0.5, progress=False, size=(64, 48),
        force=True, solver="direct")
    assert "`direct`" in (out / "report.md").read_text() and not (out / LOCK).exists()
