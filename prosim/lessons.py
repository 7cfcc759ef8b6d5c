"""The lessons (``lessons/NN_topic.md``, MyST markdown notebooks): run them, make student copies.

A solution is marked in a code cell by the lines ``# BEGIN SOLUTION`` and ``# END
SOLUTION`` (everything between them is the solution), and in the prose by
``<!-- BEGIN SOLUTION -->`` and ``<!-- END SOLUTION -->``. A student copy replaces each code
solution by one line asking for it and drops the prose ones; the check cell after each
exercise then fails until the student's answer is right.

Wrong answers that an exercise's check must reject sit in the prose after its check cell,
in a comment no page shows and no student copy keeps::

    <!-- WRONG ANSWERS
    ```python
    Q = ...   # the plates' formula
    ```
    -->

each fenced block one plausible wrong answer, put in place of the solution by
:func:`probe_wrong_answers`, which runs the lesson and asks that the check cell refuse each.
"""
from __future__ import annotations

import re
import time
from pathlib import Path

from .errors import ProsimError
from .files import write_text
from .quick import quick

FOLDER = Path(__file__).resolve().parent.parent / "lessons"
CODE = re.compile(r"^([ \t]*)# BEGIN SOLUTION[^\n]*\n.*?^[ \t]*# END SOLUTION[^\n]*\n", re.S | re.M)
PROSE = re.compile(r"<!-- BEGIN SOLUTION -->.*?<!-- END SOLUTION -->\n?", re.S)
WRONG = re.compile(r"<!-- WRONG ANSWERS\n(.*?)-->\n?", re.S)
FENCE = re.compile(r"```python\n(.*?)```", re.S)
SOLUTION = re.compile(r"(^[ \t]*# BEGIN SOLUTION[^\n]*\n)(.*?)(^[ \t]*# END SOLUTION)", re.S | re.M)
ASK = "# Your answer here: the check cell below says when it is right.\n"


def lessons(folder: Path = FOLDER) -> list[Path]:
    """The lesson files in order (their names start with the lesson's number)."""
    found = sorted(Path(folder).glob("[0-9][0-9]_*.md"))
    if not found:
        raise ProsimError(f"no lessons in {folder}: they are files named NN_topic.md")
    return found


def student_copy(text: str) -> str:
    """A lesson's text with its solutions taken out (see the module's text). Unbalanced
    markers are an error naming the line, so no solution is ever left in by accident."""
    out = CODE.sub(lambda m: m.group(1) + ASK, text)
    out = PROSE.sub("", out)
    out = WRONG.sub("", out)
    for marker in ("BEGIN SOLUTION", "END SOLUTION"):
        if marker in out:
            line = out[:out.index(marker)].count("\n") + 1
            raise ProsimError(f"an unmatched '{marker}' marker is left at line {line} of the "
                              "student copy: pair every BEGIN SOLUTION with an END SOLUTION")
    return out


def write_student_copies(out, folder: Path = FOLDER, force: bool = False) -> list[Path]:
    """Student copies of every lesson into the folder ``out`` (an existing copy is kept
    unless ``force``)."""
    out = Path(out)
    written = []
    for lesson in lessons(folder):
        target = out / lesson.name
        if target.exists() and not force:
            raise ProsimError(f"{target} exists; give another folder, or --force")
        out.mkdir(parents=True, exist_ok=True)
        write_text(target, student_copy(lesson.read_text()))
        written.append(target)
    return written


def read(path):
    """A lesson as a notebook (jupytext, MyST); a lesson with no code cells is an error."""
    import jupytext

    notebook = jupytext.read(path, fmt="md:myst")
    if not any(cell.cell_type == "code" for cell in notebook.cells):
        raise ProsimError(f"{path} has no code cells: is it MyST markdown, with "
                          "```{code-cell} python blocks?")
    return notebook


def execute(path, timeout: int = 600, notebook=None) -> float:
    """Run every cell of a lesson (a MyST markdown file) in a fresh kernel; returns the
    seconds. A failing cell raises nbclient's CellExecutionError with its traceback.
    ``notebook``: the lesson as :func:`read` gives it, to look at its outputs afterwards."""
    from nbclient import NotebookClient

    notebook = read(path) if notebook is None else notebook
    start = time.perf_counter()
    # the kernel's own log shows errors only: not its warning, on every lesson, that it
    # talks over local TCP without encryption (as every local Jupyter kernel does)
    NotebookClient(notebook, timeout=timeout, kernel_name="python3",
                   extra_arguments=["--IPKernelApp.log_level=ERROR"],
                   resources={"metadata": {"path": str(Path(path).parent)}}).execute()
    return time.perf_counter() - start


def _is_check(source: str) -> bool:
    return "check(" in source or "check_that(" in source


def probe_wrong_answers(path, timeout: int = 600, notebook=None) -> list[dict]:
    """Run a lesson cell by cell; after each exercise's check cell has accepted the right
    answer, put each of its wrong answers (see the module's text) in the solution's place,
    run the cells from there to the check again, and then the right answer back. A cell
    that fails with the right answer raises CellExecutionError, as :func:`execute` does,
    so one probe is also the lesson's run: ``notebook`` (as :func:`read` gives it) ends
    with the outputs of the right answers, for a look at them afterwards.

    Returns
    -------
    list of dict
        Per wrong answer: ``exercise`` (its solution block's number in the lesson, from 1;
        an exercise in two parts has two), ``answer`` (its first line), and ``outcome``:
        "rejected" (the check raised AssertionError), or what happened instead
        ("accepted", or "raised NameError before or in its check").
    """
    from nbclient import NotebookClient
    from nbclient.exceptions import CellExecutionError
    from nbformat.v4 import new_code_cell

    notebook = read(path) if notebook is None else notebook
    client = NotebookClient(notebook, timeout=timeout, kernel_name="python3",
                            extra_arguments=["--IPKernelApp.log_level=ERROR"],
                            resources={"metadata": {"path": str(Path(path).parent)}})
    # the sources as read: nbclient puts each cell it runs into the notebook at its index
    cells = [(cell.cell_type, cell.source) for cell in notebook.cells]
    results, solution, exercise = [], None, 0

    def run(source, index):
        cell = new_code_cell(source, metadata=dict(notebook.cells[index].metadata))
        client.execute_cell(cell, index)

    with client.setup_kernel():
        for index, (kind, source) in enumerate(cells):
            if kind == "code":
                run(source, index)
                if SOLUTION.search(source):
                    solution, exercise = index, exercise + 1
                continue
            for block in WRONG.findall(source):
                if solution is None:
                    raise ProsimError(f"{path}: wrong answers before any solution cell")
                check = next(k for k in range(solution + 1, index)
                             if cells[k][0] == "code" and _is_check(cells[k][1]))
                for answer in FENCE.findall(block):
                    wrong = SOLUTION.sub(lambda m: m.group(1) + answer + m.group(3),
                                         cells[solution][1])
                    outcome = "accepted"
                    try:
                        run(wrong, solution)
                        for k in range(solution + 1, check + 1):
                            if cells[k][0] == "code":
                                run(cells[k][1], k)
                    except CellExecutionError as error:
                        outcome = "rejected" if error.ename == "AssertionError" else \
                            f"raised {error.ename} before or in its check"
                    results.append({"exercise": exercise, "outcome": outcome,
                                    "answer": answer.strip().splitlines()[0]})
                for k in range(solution, check + 1):          # the right answer back
                    if cells[k][0] == "code":
                        run(cells[k][1], k)
    return results


RUNTIME_ROW = re.compile(r"^(\| \d+ \| \[[^\]]*\]\((\d\d_\w+)\.md\) \|.*\| )([^|]*)( \|)$", re.M)
TOTAL = re.compile(r"(one run of all \w+ with nothing else running,\n)[\d.]+ minutes in all")


def write_runtimes(seconds: dict[str, float], readme: Path = FOLDER / "README.md") -> Path:
    """Put each lesson's runtime (``seconds``: lesson stem -> seconds, every lesson's, from
    one quick run) into the last column of ``readme``'s table, and their sum under it
    (issue 25: the figures quoted come from a run that can be repeated)."""
    readme = Path(readme)
    if not quick():
        raise ProsimError("the lessons' runtimes are those of quick mode: run with "
                          "PROSIM_QUICK=1")
    text = readme.read_text()
    rows = {m.group(2) for m in RUNTIME_ROW.finditer(text)}
    if rows != set(seconds):
        raise ProsimError(f"{readme}'s table lists {sorted(rows)}, and the run gave "
                          f"{sorted(seconds)}: run every lesson (no names) to write it")
    text = RUNTIME_ROW.sub(lambda m: f"{m.group(1)}{seconds[m.group(2)]:.0f} s{m.group(4)}",
                           text)
    text, found = TOTAL.subn(lambda m: f"{m.group(1)}{sum(seconds.values()) / 60:.1f} "
                                       "minutes in all", text)
    if not found:
        raise ProsimError(f"{readme} has no sentence '... one run of all ... with nothing "
                          "else running,\\nN minutes in all' for the total")
    return write_text(readme, text)
