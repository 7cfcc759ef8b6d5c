"""Checks that reject the plausible wrong answers (issue 25): in every lesson that lists
them (``<!-- WRONG ANSWERS -->`` after an exercise's check), each exercise has at least two,
and its check refuses every one, while it accepts the right answer (the lesson runs)."""
import pytest

from prosim.lessons import WRONG, lessons, probe_wrong_answers, student_copy
from tests.helpers import LESSON_HEADER

LISTED = [p for p in lessons() if WRONG.search(p.read_text())]


def test_some_lessons_list_wrong_answers_and_no_student_copy_keeps_them():
    assert LISTED
    for path in LISTED:
        assert "WRONG ANSWERS" not in student_copy(path.read_text())


@pytest.mark.parametrize("lesson", LISTED, ids=lambda p: p.stem)
def test_every_check_rejects_its_wrong_answers(lesson, probed_lessons):
    results = probed_lessons.get(lesson.stem)
    if results is None:                # tests/test_lessons.py did not run it
        results = probe_wrong_answers(lesson)
    by_exercise = {}
    for r in results:
        by_exercise.setdefault(r["exercise"], []).append(r)
    assert all(len(v) >= 2 for v in by_exercise.values()), by_exercise
    accepted = [r for r in results if r["outcome"] != "rejected"]
    assert not accepted, "\n".join(f"exercise {r['exercise']}: {r['answer']!r}: "
                                   f"{r['outcome']}" for r in accepted)


def test_a_check_that_passes_a_wrong_answer_is_caught(tmp_path):
    lesson = tmp_path / "01_weak.md"
    lesson.write_text(LESSON_HEADER + """# Lesson 1: a weak check

```{code-cell} python
# BEGIN SOLUTION
x = 2
# END SOLUTION
```

```{code-cell} python
from prosim.testing import check_that
check_that("x is positive", x > 0, "x must be above zero")
```

<!-- WRONG ANSWERS
```python
x = 3
```
```python
x = -1
```
-->
""")
    outcomes = [r["outcome"] for r in probe_wrong_answers(lesson)]
    assert outcomes == ["accepted", "rejected"]


def test_every_exercise_of_every_lesson_lists_wrong_answers():
    """Each solution cell is followed, before the next one, by a WRONG ANSWERS comment."""
    from prosim.lessons import SOLUTION, read

    bare = []
    for path in lessons():
        cells = read(path).cells
        solutions = [k for k, c in enumerate(cells)
                     if c.cell_type == "code" and SOLUTION.search(c.source)]
        for k, start in enumerate(solutions):
            end = solutions[k + 1] if k + 1 < len(solutions) else len(cells)
            if not any(c.cell_type == "markdown" and WRONG.search(c.source)
                       for c in cells[start + 1:end]):
                bare.append(f"{path.name}: exercise {k + 1} (cell {start})")
    assert not bare, "no wrong answers listed for:\n" + "\n".join(bare)
