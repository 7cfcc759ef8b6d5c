"""The lessons (``lessons/NN_topic.md``, MyST markdown notebooks): run them, make student copies.

A solution is marked in a code cell by the lines ``# BEGIN SOLUTION`` and ``# END
SOLUTION`` (everything between them is the solution), and in the prose by
``<!-- BEGIN SOLUTION -->`` and ``<!-- END SOLUTION -->``. A student copy replaces each code
solution by one line asking for it and drops the prose ones; the check cell after each
exercise then fails until the student's answer is right.
"""
from __future__ import annotations

import re
import time
from pathlib import Path

from .errors import ProsimError
from .files import write_text

FOLDER = Path(__file__).resolve().parent.parent / "lessons"
CODE = re.compile(r"^([ \t]*)# BEGIN SOLUTION[^\n]*\n.*?^[ \t]*# END SOLUTION[^\n]*\n", re.S | re.M)
PROSE = re.compile(r"<!-- BEGIN SOLUTION -->.*?<!-- END SOLUTION -->\n?", re.S)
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
        raise ProsimError(f"{path} has no code cells: is it MyST markdown, with ```{{code-cell}} python blocks?")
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
