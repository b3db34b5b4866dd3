"""The ecat_learning reader: the real files (skipped if absent) and tolerated / refused bad inputs."""

from __future__ import annotations

import numpy as np
import pytest

from lfo.capture.ecat_learning import SLOTS, find_files, read_file, read_sessions
from lfo.utils.errors import InputError
from tests.helpers.events_synth import face_corners, rig, write_xml

GOOD_RIG = ",".join(["0.1,0.2,1.5"] * 13)


def _frame(no: int, glyph: str | None = None, extra: str = "") -> str:
    g = glyph or ",".join(f"{v:.5f}" for v in face_corners(0.0, 0.0).ravel())
    g2 = ",".join(f"{v:.5f}" for v in face_corners(0.4, 0.1).ravel())
    return f'<frame no="{no}"><o type="rig">{GOOD_RIG}</o><o type="glyph">{g}</o><o type="glyph">{g2}</o>{extra}</frame>'


def _doc(frames: str, events: str = '<event start="0" end="3">Subject,Theme,Object,pushes,To</event>') -> str:
    return f"<?xml version='1.0' encoding='utf-8'?><project><session name=\"s1\"><data>{frames}</data>" \
           f"<events>{events}</events></session></project>"


def test_real_files_read(real_learning):
    files = find_files(real_learning)
    assert len(files) == 15
    sessions = read_sessions(real_learning)
    assert len(sessions) >= 200
    assert len({s.key for s in sessions}) == len(sessions)  # names repeat across files, keys don't
    s = sessions[0]
    assert s.rig.shape == (s.length, 13, 3) and s.glyphs.shape == (s.length, 2, 4, 3)
    assert np.isfinite(s.rig).all()
    labels = {ev.label for s in sessions for ev in s.events}
    assert "Subject,Theme,Object,pushes,To" in labels and "None,None,None,None,None" in labels
    verbs = {ev.slots[3] for s in sessions for ev in s.events}
    assert verbs == {"pushes", "pulls", "rolls", "slides", "None"}
    assert all(0 <= ev.start < ev.end <= s.length for s in sessions for ev in s.events)
    assert sum(len(s.events) for s in sessions) > 2500


def test_bom_infinities_gaps_unknown_elements(tmp_path):
    bad_glyph = ",".join(["∞"] * 3 + ["0.1"] * 9)
    nan_glyph = ",".join(["NaN"] + ["0.1"] * 11)
    frames = _frame(0) + _frame(1, bad_glyph) + _frame(3, nan_glyph, extra="<mystery>1</mystery>") + _frame(4)
    frames += "<comment>x</comment>"
    p = tmp_path / "pushto.xml"
    p.write_bytes(b"\xef\xbb\xbf" + _doc(frames).encode("utf-8"))
    (s,) = read_file(p)
    assert s.length == 5
    assert np.isnan(s.glyphs[2]).all() and np.isnan(s.rig[2]).all()  # frame 2 missing: a gap
    assert np.isnan(s.glyphs[1, 0]).all() and np.isfinite(s.glyphs[1, 1]).all()  # only the ∞ face dropped
    assert np.isnan(s.glyphs[3, 0]).all()
    notes = " ".join(s.notes)
    assert "missing frame" in notes and "non-finite" in notes and "mystery" in notes and "comment" in notes
    assert s.events[0].slots == ("Subject", "Theme", "Object", "pushes", "To")
    assert dict(zip(SLOTS, s.events[0].slots))["Prep"] == "To"


def test_bad_labels_skipped_and_spans_clipped(tmp_path):
    events = ('<event start="0" end="9">Subject,Theme,Object,pushes,To </event>'
              '<event start="0" end="2">Subject,Theme</event>'
              '<event start="x" end="2">Subject,Theme,Object,pushes,To</event>')
    p = tmp_path / "f.xml"
    p.write_text(_doc(_frame(0) + _frame(1) + _frame(2), events), encoding="utf-8")
    (s,) = read_file(p)
    assert [(e.start, e.end) for e in s.events] == [(0, 3)]
    assert s.events[0].slots[-1] == "To"  # trailing space stripped
    assert any("skipped" in n for n in s.notes) and any("clipped" in n for n in s.notes)


@pytest.mark.parametrize("text, expected", [
    ("<project><session name='a'><data><frame no='0'>", "malformed or truncated"),
    ("not xml at all", "malformed or truncated"),
    ("<session name='a'><data></data></session>", "expected <project>"),
    ("<project></project>", "no <session> with frames"),
    ("<project><session name='a'><data/></session></project>", "no <session> with frames"),
])
def test_refused_inputs_name_the_file(tmp_path, text, expected):
    p = tmp_path / "broken.xml"
    p.write_text(text, encoding="utf-8")
    with pytest.raises(InputError) as err:
        read_file(p)
    assert expected in str(err.value) and str(p) in str(err.value)


def test_missing_paths(tmp_path):
    with pytest.raises(InputError, match="no such file"):
        read_file(tmp_path / "absent.xml")
    with pytest.raises(InputError, match="no \\*.xml"):
        find_files(tmp_path)


def test_round_trip_of_generated_file(tmp_path):
    rigs = np.stack([rig((0.1 * i, 0.0)) for i in range(4)])
    glyphs = np.stack([[face_corners(0.1 * i, 0), face_corners(0.5, 0.2)] for i in range(4)])
    p = write_xml(tmp_path / "g.xml", [("a", rigs, glyphs, [(0, 4, "None,Subject,Theme,rolls,Past")])], bom=True)
    (s,) = read_file(p)
    np.testing.assert_allclose(s.rig, rigs, atol=1e-5)
    np.testing.assert_allclose(s.glyphs, glyphs, atol=1e-5)
    assert s.key == "g/a"
