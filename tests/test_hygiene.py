"""The suite's own rules, checked on its sources: real data only through the fixtures, plain imports."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
SOURCES = sorted(p for p in TESTS.rglob("*.py") if p.name != "test_hygiene.py")
#: Where the path to ../shared/data may be spelled: the fixtures that skip with the reason.
DATA_HOMES = {TESTS / "conftest.py", TESTS / "events" / "conftest.py", TESTS / "helpers" / "events_synth.py"}


def _code(path: Path) -> str:
    return path.read_text(encoding="utf-8")


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(TESTS)))
def test_project_modules_are_imported_plainly(path):
    """An importorskip of the project's own module turns an import error into a skip."""
    assert not re.search(r"importorskip\(\s*['\"]lfo", _code(path))


@pytest.mark.parametrize("path", sorted(set(SOURCES) - DATA_HOMES), ids=lambda p: str(p.relative_to(TESTS)))
def test_real_data_is_reached_only_through_the_fixtures(path):
    """A path to ../shared built in a test module escapes the marker and the skip with a reason."""
    code = _code(path)
    assert not re.search(r"['\"]shared['\"]\s*\)?\s*/|/\s*['\"]shared['\"]|\.\./shared/data['\"]", code), \
        "use the shared_data (or real_learning) fixture"
    assert "SHARED_DATA" not in code and "LEARNING" not in code.replace("real_learning", "")


def test_the_marker_follows_the_fixture():
    """A test that takes the fixture but carries no marker in its file is still selected by the marker."""
    listed = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", "-m", "shared_data",
                             "-p", "no:cacheprovider", "tests/core/test_ratings.py"],
                            cwd=TESTS.parent, capture_output=True, text=True).stdout.splitlines()
    assert "tests/core/test_ratings.py::test_the_released_grades_read" in listed
    assert not any("test_malformed_and_missing_files" in line for line in listed)
