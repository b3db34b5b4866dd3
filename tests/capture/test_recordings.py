"""``python -m lfo.capture path=<15-class recordings>``: whole performances of to / from / past as
closer / away / past demonstrations (lfo.capture.recordings), on the real files and on bad ones."""

from __future__ import annotations

import subprocess
import sys
from collections import Counter

import numpy as np
import pytest

from lfo.capture.demos import load_captures
from lfo.capture.recordings import MANNERS, is_recordings
from lfo.core.demonstration import load_trajectories
from tests.helpers.events_synth import LABELS, rig, session_frames, synthetic_file, write_xml


def run(args, cwd):
    return subprocess.run([sys.executable, "-m", "lfo.capture", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=300)


@pytest.mark.shared_data
def test_real_recordings_become_closer_away_past(shared_data):
    """212 of the 215 sessions are read (71 closer, 71 away, 70 past); each of the 3 others is a
    counted warning with its reason; the Theme (the block that moves most) is the mover."""
    result = load_captures(shared_data / "ecat_learning")
    assert Counter(d.action for d in result.demos) == {"closer": 71, "away": 71, "past": 70}
    assert len(result.reports) == 15 and sum(r.skipped for r in result.reports) == 3
    skipped = [n for r in result.reports for n in r.notes if " skipped: " in n]
    assert len(skipped) == 3 and any("never seen" in n for n in skipped) and any("neither block moves" in n for n in skipped)
    for d in result.demos:
        src = d.source
        assert src["manner"] in MANNERS and src["recording"].endswith(".xml") and src["slots"].endswith(
            {"closer": "To", "away": "From", "past": "Past"}[d.action])
        assert src["motion_m"][d.moving] == max(src["motion_m"])
        assert np.isfinite(d.frames).all() and set(src["filled"]) == set(d.names)
        # a margin of 15 frames after the span, the part the file lacks held still and counted as filled
        assert len(d.frames) >= src["span"][1] + 16
        if "held_from" in src:
            held = d.frames[src["held_from"]:]
            assert (held == held[:1]).all() and all(r[-1][1] == len(d.frames) - 1 for r in src["filled"].values())
    assert all(r.demonstrations + r.skipped > 0 for r in result.reports)


def test_generated_recordings_read_with_the_mover_and_manner(tmp_path):
    synthetic_file(tmp_path / "pushto.xml", "To", 3, seed=1)
    synthetic_file(tmp_path / "pushfrom.xml", "From", 2, seed=2)
    assert is_recordings(tmp_path) and is_recordings(tmp_path / "pushto.xml")
    result = load_captures(tmp_path)
    assert Counter(d.action for d in result.demos) == {"closer": 3, "away": 2}
    for d in result.demos:
        assert d.moving == 0 and d.source["manner"] == "push"  # block 0 is pushed, block 1 stays
        gap0 = np.linalg.norm(d.frames[0, 0, :2] - d.frames[0, 1, :2])
        gap1 = np.linalg.norm(d.frames[-1, 0, :2] - d.frames[-1, 1, :2])
        assert (gap1 < gap0) == (d.action == "closer")


def test_unusable_sessions_are_counted_warnings(tmp_path):
    rng = np.random.default_rng(0)
    rigs, glyphs = session_frames("To", rng)
    still_rigs = np.stack([rig(np.zeros(2))] * 40)
    still = np.repeat(glyphs[:1], 40, axis=0)  # nobody moves anything
    unlabelled = [(0, 20, "Subject,Theme,Object,pushes,Into")]
    write_xml(tmp_path / "pushto.xml", [
        ("good", rigs, glyphs, [(5, 55, LABELS["To"])]),
        ("still", still_rigs, still, [(0, 30, LABELS["To"])]),
        ("other", rigs, glyphs, unlabelled),
    ])
    result = load_captures(tmp_path)
    assert len(result.demos) == 1 and result.demos[0].source["session"].endswith("good")
    (report,) = result.reports
    assert report.skipped == 2 and report.demonstrations == 1
    notes = " | ".join(report.notes)
    assert "still skipped: neither block moves" in notes and "other skipped: no window labelled" in notes


def test_cli_summary_per_file_and_bad_input(tmp_path):
    (tmp_path / "data").mkdir()
    synthetic_file(tmp_path / "data" / "pullto.xml", "To", 2, seed=3)
    r = run(["path=data", "out=demos.json", "quiet=true"], cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "total (1 recording files)" in r.stdout and "pullto" in r.stdout
    assert [d.action for d in load_trajectories(tmp_path / "demos.json")] == ["closer", "closer"]
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "pushto.xml").write_text("<project><session name='a'><data>", encoding="utf-8")
    r = run(["path=bad", "out=bad.json", "quiet=true"], cwd=tmp_path)
    assert r.returncode == 2 and not (tmp_path / "bad.json").exists()
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "pushto.xml" in lines[0] and "malformed or truncated" in lines[0]
