"""ECAT reader: both layouts, the byte-order mark, infinite corners, notes, unknown elements."""

from __future__ import annotations

import numpy as np
import pytest

from lfo.capture.ecat import find_sessions, read_session
from lfo.utils.errors import InputError
from tests.helpers.ecat_fixture import NAMES, default_poses, to_camera, top_face, write_session


@pytest.mark.parametrize("bom", [True, False])
def test_reads_3d_only_session(tmp_path, bom):
    path = write_session(tmp_path / "S1", bom=bom)
    s = read_session(path.parent)  # the folder works as well as the file
    assert s.names == list(NAMES)
    assert s.length == 90 and s.name == "S1"
    assert [len(b.seen_frames) for b in s.blocks.values()] == [90, 90]
    assert s.dropped_faces == 0 and s.notes == []
    assert [f for f, _ in s.table] == [0, 89] and s.table[0][1].shape == (4, 3)
    ann = s.annotations[0]
    assert (ann.id, ann.start, ann.end) == ("a1", 20, 60)
    assert ann.text == "Slide Shell toward Stella Artois"  # trailing space trimmed
    faces = s.blocks["Shell"].faces[5]
    assert len(faces) == 2 and faces[0].code.dtype == np.uint8 and faces[0].code.shape == (25,)
    np.testing.assert_allclose(faces[0].corners, to_camera(top_face(default_poses()[5, 0])), atol=1e-6)


def test_native_layout_infinite_corners_and_absent_files(tmp_path):
    path = write_session(tmp_path / "N", native=True, infinite={0: [3, 4, 5]}, extra=True)
    s = read_session(path)
    assert s.dropped_faces == 3 and s.blocks["Shell"].dropped == 3
    assert len(s.blocks["Shell"].faces[3]) == 1  # the side face survives
    assert any("absent" in n and "rig_1.xml" in n for n in s.notes)
    assert any("body rig" in n for n in s.notes)
    # the 2-D pixel markers are not read as 3-D faces
    assert len(s.blocks["Shell"].frames) == 2 * 90 - 3


def test_missing_frames_are_absent(tmp_path):
    s = read_session(write_session(tmp_path / "G", unseen={1: list(range(30, 50))}))
    seen = s.blocks["Stella Artois"].seen_frames
    assert len(seen) == 70 and not np.isin(np.arange(30, 50), seen).any()


def test_find_sessions_sorted(tmp_path):
    for name in ("b/S2", "a/S1", "b/S1"):
        write_session(tmp_path / name)
    found = find_sessions(tmp_path)
    assert [p.parent.relative_to(tmp_path).as_posix() for p in found] == ["a/S1", "b/S1", "b/S2"]
    assert find_sessions(found[0]) == [found[0]]
    empty = tmp_path / "empty"
    empty.mkdir()
    with pytest.raises(InputError, match="no ECAT sessions"):
        find_sessions(empty)


def test_real_sessions(shared_data):
    sessions = find_sessions(shared_data / "ecat")
    assert len(sessions) == 6
    total = 0
    for p in sessions:
        s = read_session(p)
        assert len(s.blocks) == 2 and set(s.blocks) == {"Shell", "Stella Artois"}
        assert all(np.isfinite(b.corners).all() for b in s.blocks.values())
        assert all(len(t) >= 4 for _, t in s.table)
        total += len(s.annotations)
        native = "Performer" in p.read_text(encoding="utf-8-sig")[:3000]
        assert any("absent" in n for n in s.notes) == native
    assert total == 110


def test_nan_and_malformed_corners_drop_the_face(tmp_path):
    path = write_session(tmp_path / "S")
    text = path.read_text(encoding="utf-8-sig")
    i = text.index("<bounding>") + len("<bounding>")
    j = text.index(",", i)
    text = text[:i] + "NaN" + text[j:]  # first face: one NaN coordinate
    k = text.index("<bounding>", j) + len("<bounding>")
    text = text[:k] + "1,2," + text[k:]  # second face: 14 numbers
    path.write_text(text, encoding="utf-8")
    s = read_session(path)
    assert s.dropped_faces == 2 and 0 not in s.blocks["Shell"].faces
    assert any("2 faces dropped" in n for n in s.notes)
