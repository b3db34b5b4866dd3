"""A corpus of bad inputs, generated in tmp_path: each gets a clear error or a counted warning."""

from __future__ import annotations

import numpy as np
import pytest

from lfo.capture.demos import load_captures
from lfo.capture.ecat import read_session
from lfo.utils.errors import InputError
from tests.helpers.ecat_fixture import default_poses, write_session

GOOD = (20, 60, "Slide Shell toward Stella Artois")


def test_truncated_xml(tmp_path):
    path = write_session(tmp_path / "S")
    path.write_bytes(path.read_bytes()[: len(path.read_bytes()) // 2])
    with pytest.raises(InputError, match=r"malformed XML at line \d+") as exc:
        read_session(path)
    assert str(path) in str(exc.value) and "\n" not in str(exc.value)


def test_wrong_root(tmp_path):
    with pytest.raises(InputError, match="root element is <project>, expected <session>"):
        read_session(write_session(tmp_path / "S", root="project"))


def test_no_table(tmp_path):
    with pytest.raises(InputError, match="no table polygon"):
        read_session(write_session(tmp_path / "S", table=False))


def test_not_a_session_file(tmp_path):
    with pytest.raises(InputError, match="no such session file"):
        read_session(tmp_path)


def test_directory_without_sessions(tmp_path):
    (tmp_path / "other.txt").write_text("x")
    with pytest.raises(InputError, match="no ECAT sessions found"):
        load_captures(tmp_path)


def test_block_never_seen_skips_its_session_with_a_warning(tmp_path):
    write_session(tmp_path / "A", unseen={1: list(range(90))})
    write_session(tmp_path / "B")
    r = load_captures(tmp_path)
    bad, good = r.reports
    assert bad.skipped == 1 and bad.demonstrations == 0 and any("never seen" in n for n in bad.notes)
    assert good.demonstrations == 1 and len(r.demos) == 1 and r.warnings == 1


def test_all_infinite_faces_are_dropped_and_counted(tmp_path):
    poses = default_poses()
    write_session(tmp_path / "A", poses, side_only=True, infinite={0: list(range(90))})
    r = load_captures(tmp_path)
    (rep,) = r.reports
    assert rep.faces_dropped == 90 and rep.skipped == 1 and not r.demos


def test_empty_span_and_unknown_sentence_are_skipped(tmp_path):
    anns = [GOOD, (50, 40, "Slide Shell toward Stella Artois"), (10, 30, "Juggle Shell over Stella Artois")]
    write_session(tmp_path / "A", annotations=anns)
    r = load_captures(tmp_path)
    (rep,) = r.reports
    assert rep.demonstrations == 1 and rep.skipped == 2
    assert any("empty span" in n for n in rep.notes) and any("no known action" in n for n in rep.notes)


def test_bad_option(tmp_path):
    write_session(tmp_path / "A")
    with pytest.raises(InputError, match="unknown capture option"):
        load_captures(tmp_path, no_such_option=3)
    with pytest.raises(InputError, match="margin"):
        load_captures(tmp_path, margin=-1)


def test_partial_infinite_faces_keep_the_session(tmp_path):
    write_session(tmp_path / "A", infinite={0: list(range(0, 90, 3))})
    r = load_captures(tmp_path, smooth=0)
    assert r.reports[0].faces_dropped == 30 and len(r.demos) == 1
    np.testing.assert_allclose(r.demos[0].frames[:, 0, :2], default_poses()[5:76, 0, :2], atol=1e-3)
