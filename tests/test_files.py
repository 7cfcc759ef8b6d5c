"""Nothing lost: atomic writes, refusals to overwrite, run-folder claims, checksums, and
saved solutions and form factors that are checked when they are read back."""
import os
import subprocess
import sys
import zipfile

import numpy as np
import pytest

from prosim import FormFactors, Solution, form_factors, solve
from prosim.errors import FileError, ProsimError
from prosim.files import (LOCK, PART, FolderClaim, checksum, checksum_table, listed_checksum,
                          npz_path, read_npz, refuse_overwrite, replacing, write_npz,
                          write_text)
from prosim.materials import Material
from prosim.testing import unit_cube


def leftovers(folder):
    return [p.name for p in folder.iterdir() if PART in p.name]


def test_a_file_is_replaced_whole_or_not_at_all(tmp_path):
    target = tmp_path / "out.txt"
    write_text(target, "first")
    with pytest.raises(RuntimeError):
        with replacing(target) as part:
            part.write_text("half of the seco")
            raise RuntimeError("killed while writing")
    assert target.read_text() == "first" and not leftovers(tmp_path)
    with replacing(target) as part:
        assert part.parent == tmp_path and part.suffix == ".txt" and PART in part.name
        part.write_text("second")
        assert target.read_text() == "first"          # until the block ends
    assert target.read_text() == "second" and not leftovers(tmp_path)


def test_a_writer_that_writes_nothing_is_an_error_not_an_empty_file(tmp_path):
    with pytest.raises(ProsimError, match="nothing was written to"):
        with replacing(tmp_path / "out.png"):
            pass
    assert not (tmp_path / "out.png").exists()


def test_an_existing_file_is_overwritten_only_when_forced(tmp_path):
    target = tmp_path / "picture.png"
    refuse_overwrite(target, force=False)             # not there: fine
    target.write_bytes(b"mine")
    with pytest.raises(ProsimError, match=r"picture.png exists; give another -o, or --force"):
        refuse_overwrite(target, force=False, instead="give another -o")
    refuse_overwrite(target, force=True)


def test_npz_names_are_what_numpy_writes():
    assert npz_path("F").name == "F.npz" and npz_path("F.npz").name == "F.npz"
    assert npz_path("run.v2").name == "run.v2.npz"


def test_a_run_folder_is_claimed_by_one_writer(tmp_path):
    folder = tmp_path / "run"
    with FolderClaim(folder):
        assert (folder / LOCK).read_text() == str(os.getpid())
        # another live process's claim: a sleeping child holds this one
        child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
        try:
            other = tmp_path / "other"
            other.mkdir()
            (other / LOCK).write_text(str(child.pid))
            with pytest.raises(ProsimError, match=rf"being written by another run \(pid "
                                                  rf"{child.pid}\)"):
                FolderClaim(other).__enter__()
        finally:
            child.kill()
            child.wait()
        # its process gone, the claim is stale and taken over
        with FolderClaim(other):
            assert (other / LOCK).read_text() == str(os.getpid())
        assert not (other / LOCK).exists() and other.exists()     # not ours to remove
    assert not folder.exists()        # created by the claim and left empty: removed


def test_a_claim_whose_pid_is_not_written_yet_is_held_for_a_moment(tmp_path):
    (tmp_path / LOCK).write_text("")
    with pytest.raises(ProsimError, match="pid not yet written"):
        FolderClaim(tmp_path).__enter__()
    os.utime(tmp_path / LOCK, (0, 0))          # a second old: its writer died
    with FolderClaim(tmp_path):
        pass


def test_a_claimed_folder_keeps_what_was_put_in_it(tmp_path):
    folder = tmp_path / "run"
    with FolderClaim(folder):
        (folder / "kept.txt").write_text("x")
    assert (folder / "kept.txt").exists() and not (folder / LOCK).exists()
    (tmp_path / "file").write_text("x")
    with pytest.raises(ProsimError, match="is a file, not a folder"):
        FolderClaim(tmp_path / "file").__enter__()


def test_checksums_listed_in_a_report_are_read_back(tmp_path):
    a, b = tmp_path / "a.npz", tmp_path / "b.png"
    a.write_bytes(b"alpha")
    b.write_bytes(b"beta")
    report = tmp_path / "report.md"
    report.write_text("# a run\n\n" + checksum_table({"a.npz": a, "b.png": b}) + "\n")
    assert listed_checksum(report, "a.npz") == checksum(a)
    assert listed_checksum(report, "b.png") == checksum(b) != checksum(a)
    assert listed_checksum(report, "c.png") is None
    assert listed_checksum(tmp_path / "none.md", "a.npz") is None


@pytest.fixture(scope="module")
def solved():
    glowing = Material("glow", reflectance=(0.5,) * 3, emission=(1.0,) * 3)
    patches = unit_cube(2, material=glowing)
    F = form_factors(patches, "analytic")
    return F, solve(patches, F, "direct")


def test_saved_files_come_back_and_name_what_they_wrote(tmp_path, solved):
    F, solution = solved
    assert F.save(tmp_path / "F") == tmp_path / "F.npz"
    assert np.array_equal(FormFactors.load(tmp_path / "F.npz").matrix, F.matrix)
    path = solution.save(tmp_path / "B.npz")
    back = Solution.load(path)
    assert np.array_equal(back.radiosity, solution.radiosity)
    assert back.patches.n == solution.patches.n and not leftovers(tmp_path)


def corrupt(path, **changes):
    """Rewrite an .npz with some arrays or info fields changed (None: removed)."""
    arrays, info = read_npz(path, "a file")
    for key, value in changes.items():
        target = info if key in info else arrays
        if value is None:
            target.pop(key)
        else:
            target[key] = value
    info.pop("format", None)
    write_npz(path, arrays, info)


@pytest.mark.parametrize("change, problem", [
    ({"radiosity": np.ones((5, 3))}, r"radiosity has shape \(5, 3\), expected \(24, 3\)"),
    ({"radiosity": np.full((24, 3), np.nan)}, "radiosity has nan at"),
    ({"areas": -np.ones(24)}, "areas must be > 0"),
    ({"radiosity": None}, "has no array 'radiosity'"),
    ({"solver": None}, "info has no 'solver'"),
    ({"corners": np.zeros((3, 4), int)}, r"corners has shape \(3, 4\), expected \(24, 4\)"),
    ({"material": np.full(24, 7)}, "its patches cannot be rebuilt"),
    ({"irradiance": np.ones((24, 2))}, "irradiance has shape"),
    ({"radiosity": np.array([["a", "b", "c"]] * 24)}, "radiosity holds"),
    ({"radiosity": np.full((24, 3), np.inf)}, "radiosity has inf at"),
    ({"radiosity": np.ones(24)}, r"radiosity has shape \(24,\)"),
    ({"areas": np.zeros(24)}, "areas must be > 0"),
    ({"areas": np.full(24, np.nan)}, "areas has nan"),
    ({"areas": np.ones(24)}, "its areas do not match its patches"),
    ({"vertices": np.full((26, 3), np.nan)}, "vertices has nan at"),
    ({"corners": np.full((24, 4), 999)}, "its patches cannot be rebuilt"),
    ({"materials": [{"name": "glow", "reflectance": [2, 2, 2]}]}, "its patches cannot be rebuilt"),
    ({"materials": [{"colour": "red"}]}, "its patches cannot be rebuilt"),
    ({"camera": {"eye": [0, 0, 0], "target": [0, 0, 0]}}, "its patches cannot be rebuilt"),
    ({"camera": {"eye": [0, 0, 0]}}, "its patches cannot be rebuilt"),
    ({"steps": "many"}, "steps is 'many'"),
    ({"steps": -1}, "steps is -1"),
    ({"converged": "yes"}, "converged is 'yes'"),
    ({"seconds": "fast"}, "seconds is 'fast'"),
    ({"parameters": [1, 2]}, "parameters is"),
])
def test_a_saved_solution_that_is_not_whole_is_a_clear_error(tmp_path, solved, change, problem):
    path = solved[1].save(tmp_path / "B.npz")
    corrupt(path, **change)
    with pytest.raises(FileError, match=problem):
        Solution.load(path)


@pytest.mark.parametrize("change, problem", [
    ({"matrix": np.ones((3, 3))}, r"matrix has shape \(3, 3\), expected \(24, 24\)"),
    ({"matrix": np.full((24, 24), np.inf)}, "matrix has inf at"),
    ({"back": np.ones((24, 2))}, "back has shape"),
    ({"method": None}, "info has no 'method'"),
    ({"matrix": np.full((24, 24), np.nan)}, "matrix has nan at"),
    ({"matrix": np.array([["x"] * 24] * 24)}, "matrix holds"),
    ({"matrix": np.ones(24)}, r"matrix has shape \(24,\), expected \(24, 24\)"),
    ({"areas": np.ones((24, 2))}, "areas has shape"),
    ({"areas": -np.ones(24)}, "areas must be > 0"),
    ({"back": np.full((24, 24), -np.inf)}, "back has -inf at"),
    ({"matrix": None}, "has no array 'matrix'"),
    ({"parameters": "resolution=3"}, "parameters is 'resolution=3'"),
    ({"method": 3}, "method is 3"),
])
def test_saved_form_factors_that_are_not_whole_are_a_clear_error(
        tmp_path, solved, change, problem):
    path = solved[0].save(tmp_path / "F.npz")
    corrupt(path, **change)
    with pytest.raises(FileError, match=problem):
        FormFactors.load(path)


@pytest.mark.parametrize("make, problem", [
    (lambda p: None, "does not exist"),
    (lambda p: p.write_bytes(b""), "cannot be read as a solution"),
    (lambda p: p.write_bytes(b"PK\x03\x04 not really a zip"), "cannot be read as a solution"),
    (lambda p: np.save(p.with_suffix(""), np.ones(3)) or os.replace(p.with_suffix(".npy"), p),
     "cannot be read as a solution"),
    (lambda p: np.savez(p, radiosity=np.ones((2, 3))), "has no readable 'info'"),
    (lambda p: np.savez(p, info="[1, 2]"), "has no readable 'info'"),
    (lambda p: np.savez(p, info='{"format": 99}'), "format 99, newer than this PROSIM"),
])
def test_files_that_are_not_solutions_are_a_clear_error(tmp_path, make, problem):
    path = tmp_path / "B.npz"
    make(path)
    with pytest.raises(FileError, match=problem):
        Solution.load(path)


def test_a_truncated_solution_is_a_clear_error(tmp_path, solved):
    path = solved[1].save(tmp_path / "B.npz")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(FileError, match="may be truncated"):
        Solution.load(path)
    assert zipfile.is_zipfile(path) is False


def test_a_solution_that_is_not_its_reports_is_refused(tmp_path, solved):
    path = solved[1].save(tmp_path / "solution.npz")
    other = tmp_path / "other.npz"
    other.write_bytes(b"another run's")
    (tmp_path / "report.md").write_text(checksum_table({"solution.npz": other}))
    with pytest.raises(FileError, match="is not the solution that the report beside it"):
        Solution.load(path)
    assert Solution.load(path, check_report=False).patches.n == 24
    (tmp_path / "report.md").write_text(checksum_table({"solution.npz": path}))
    assert Solution.load(path).patches.n == 24
