"""The lessons: each runs with its solutions; student copies lose them and then fail their
checks; nothing a lesson printed is committed."""
import subprocess

import pytest

from prosim.errors import ProsimError
from prosim.lesson_figures import unbacked_figures
from prosim.lessons import (FOLDER, execute, lessons, probe_wrong_answers, read, student_copy,
                            write_student_copies)


@pytest.mark.parametrize("lesson", lessons(), ids=lambda p: p.stem)
def test_every_lesson_runs_with_its_solutions(lesson, executed_lessons, probed_lessons):
    """One run per lesson: cell by cell, trying each exercise's wrong answers on the way
    (tests/test_wrong_answers.py reads what they did); a failing cell with a right answer
    raises with its traceback."""
    notebook = read(lesson)
    probed_lessons[lesson.stem] = probe_wrong_answers(lesson, notebook=notebook)
    executed_lessons[lesson.stem] = notebook


@pytest.mark.parametrize("lesson", lessons(), ids=lambda p: p.stem)
def test_no_figure_in_a_lessons_prose_drifts_from_its_run(lesson, executed_lessons):
    """Every figure the prose quotes is one the run printed or a cell sets or asserts
    (prosim.lesson_figures says what counts), so a quoted figure cannot go stale."""
    notebook = executed_lessons.get(lesson.stem)
    if notebook is None:
        notebook = read(lesson)
        execute(lesson, notebook=notebook)
    unbacked = unbacked_figures(notebook)
    assert not unbacked, (f"{lesson.name} quotes figures its run does not give (print them, "
                          "assert them, or name their source):\n" + "\n".join(unbacked))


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


@pytest.mark.parametrize("lesson", lessons(), ids=lambda p: p.stem)
def test_every_student_copy_runs_up_to_its_first_check_and_fails_there(lesson, tmp_path):
    """Everything before the first exercise runs without its solution, and the first check
    cell (not an earlier one) is where the missing answer shows."""
    from nbclient.exceptions import CellExecutionError

    path = tmp_path / lesson.name
    path.write_text(student_copy(lesson.read_text()))
    notebook = read(path)
    with pytest.raises(CellExecutionError, match="NameError|AssertionError"):
        execute(path, notebook=notebook)
    code = [cell for cell in notebook.cells if cell.cell_type == "code"]
    failed = next(cell for cell in code
                  if any(out.get("output_type") == "error" for out in cell.get("outputs", [])))
    asked = next(k for k, cell in enumerate(code) if "Your answer here" in cell.source)
    checked = next(k for k, cell in enumerate(code)
                   if k >= asked and ("check(" in cell.source or "check_that(" in cell.source))
    assert asked <= code.index(failed) <= checked, \
        f"the first failure is not the first exercise or its check:\n{failed.source}"


def test_the_runtimes_go_into_the_lessons_readme_from_one_quick_run(tmp_path, monkeypatch):
    from prosim.lessons import write_runtimes

    readme = tmp_path / "README.md"
    readme.write_text("| # | lesson | what | runtime |\n|---|---|---|---|\n"
                      "| 1 | [A first image](01_first_image.md) | a b | 24 s |\n"
                      "| 2 | [The equation](02_radiosity_equation.md) | c | 12 s |\n\n"
                      "Runtimes: one run of all two with nothing else running,\n"
                      "0.6 minutes in all.\n")
    monkeypatch.setenv("PROSIM_QUICK", "1")
    write_runtimes({"01_first_image": 21.4, "02_radiosity_equation": 9.6}, readme)
    text = readme.read_text()
    assert "| a b | 21 s |" in text and "| c | 10 s |" in text
    assert "nothing else running,\n0.5 minutes in all." in text
    with pytest.raises(ProsimError, match="run every lesson"):
        write_runtimes({"01_first_image": 21.4}, readme)
    monkeypatch.delenv("PROSIM_QUICK")
    with pytest.raises(ProsimError, match="PROSIM_QUICK=1"):
        write_runtimes({"01_first_image": 21.4, "02_radiosity_equation": 9.6}, readme)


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
