import os

os.environ.setdefault("PROSIM_QUICK", "1")

import pytest  # noqa: E402


@pytest.fixture(scope="session")
def executed_lessons():
    """The lessons tests/test_lessons.py has run, by file stem (notebooks with their outputs):
    tests/test_site.py builds the course site from these rather than run each lesson twice."""
    return {}


@pytest.fixture(scope="session")
def probed_lessons():
    """What each lesson's run in tests/test_lessons.py found of its wrong answers, by file
    stem (prosim.lessons.probe_wrong_answers: the same run also gives the notebook), for
    tests/test_wrong_answers.py."""
    return {}
