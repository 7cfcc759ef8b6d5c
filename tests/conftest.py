import os

os.environ.setdefault("PROSIM_QUICK", "1")

import pytest  # noqa: E402


@pytest.fixture(scope="session")
def executed_lessons():
    """The lessons tests/test_lessons.py has run, by file stem (notebooks with their outputs):
    tests/test_site.py builds the course site from these rather than run each lesson twice."""
    return {}
