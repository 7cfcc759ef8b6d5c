"""The lessons: each runs with its solutions; student copies lose them and then fail their
checks; nothing a lesson printed is committed."""
import subprocess

import pytest

from prosim.errors import ProsimError
from prosim.lessons import FOLDER, execute, lessons, student_copy, write_student_copies


@pytest.mark.parametrize("lesson", lessons(), ids=lambda p: p.stem)
def test_every_lesson_runs_with_its_solutions(lesson):
    execute(lesson)          # a failing cell raises with its traceback


def test_a_student_copy_has_no_solutions_and_fails_its_first_check(tmp_path):
    from nbclient.exceptions import CellExecutionError

    source = (FOLDER / "02_radiosity_equation.md").read_text()
    copy = student_copy(source)
    assert "BEGIN SOLUTION" not in copy and "np.linalg.solve(M, E)" not in copy
    assert "Your answer here" in copy and copy.count("check(") == source.count("check(")
    assert "Each row's off-diagonal entries" not in copy        # the prose solution too
    path = tmp_path / "02_radiosity_equation.md"
    path.write_text(copy)
    with pytest.raises(CellExecutionError, match="NameError|AssertionError"):
        execute(path)


def test_student_copies_are_written_once_and_unmatched_markers_refused(tmp_path):
    written = write_student_copies(tmp_path)
    assert [p.name for p in written] == [p.name for p in lessons()]
    with pytest.raises(ProsimError, match="exists"):
        write_student_copies(tmp_path)
    with pytest.raises(ProsimError, match="unmatched 'BEGIN SOLUTION'.*line 2"):
        student_copy("x = 1\n# BEGIN SOLUTION\nanswer = 2\n")


def test_no_lesson_output_is_committed():
    tracked = subprocess.run(["git", "ls-files", "lessons"], capture_output=True, text=True,
                             cwd=FOLDER.parent).stdout.split()
    assert tracked and not [p for p in tracked if p.endswith(".ipynb") or "_build" in p]
