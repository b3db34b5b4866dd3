"""``python -m lfo.capture``: output file, summary table, plots, and the bad-input contract."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from lfo.core.demonstration import load_trajectories
from tests.helpers.ecat_fixture import write_markers, write_session

REPO = Path(__file__).resolve().parents[2]


def run(args, cwd):
    return subprocess.run([sys.executable, "-m", "lfo.capture", *args], cwd=cwd, capture_output=True, text=True, timeout=120)


@pytest.fixture
def sessions(tmp_path):
    write_markers(tmp_path / "data" / "markers.json")
    write_session(tmp_path / "data" / "SlideToward" / "Session1",
                  annotations=[(20, 60, "Slide Shell toward Stella Artois "), (30, 20, "Slide Shell toward Stella Artois")])
    write_session(tmp_path / "data" / "SlideAway" / "Session2", native=True,
                  annotations=[(20, 60, "Slide Shell away from Stella Artois")])
    return tmp_path


def test_cli_writes_demonstrations_summary_and_plots(sessions):
    # relative paths resolve against the user's working directory, not the repository
    r = run(["path=data", "out=out/demos.json", "margin=5", "plot=plots", "quiet=true"], cwd=sessions)
    assert r.returncode == 0, r.stderr
    demos = load_trajectories(sessions / "out" / "demos.json")
    assert [d.action for d in demos] == ["away", "closer"]  # sessions sorted by path
    d = demos[1]
    assert d.source == {"session": "SlideToward/Session1", "annotation": "a1", "span": [20, 60], "frame0": 15,
                        "text": "Slide Shell toward Stella Artois",
                        "filled": {"Shell": [], "Stella Artois": []}}  # every frame seen
    assert len(d.frames) == 60 - 20 + 1 + 2 * 5 and d.moving == 0 and d.names == ["Shell", "Stella Artois"]
    assert d.table == pytest.approx((-0.762, -0.762, 0.762, 0.762), abs=1e-3)
    raw = json.loads((sessions / "out" / "demos.json").read_text())
    assert raw[0]["format"] == "lfo.trajectory/1" and "frames" in raw[0]
    assert "total (2 sessions)" in r.stdout and "salience" in r.stdout
    assert "warning: SlideToward/Session1" in r.stderr and "empty span" in r.stderr
    assert sorted(p.name for p in (sessions / "plots").iterdir()) == [
        "SlideAway_Session2_a1.png", "SlideToward_Session1_a1.png"]


@pytest.mark.parametrize("case", ["missing", "empty", "truncated", "no_table", "override", "no_path"])
def test_cli_bad_input_is_one_line_exit_2_no_output(tmp_path, case):
    args = ["path=data", "out=demos.json"]
    if case == "no_path":
        args = ["out=demos.json"]
    elif case == "empty":
        (tmp_path / "data").mkdir()
    elif case == "truncated":
        p = write_session(tmp_path / "data" / "S")
        p.write_bytes(p.read_bytes()[:2000])
    elif case == "no_table":
        write_session(tmp_path / "data" / "S", table=False)
    elif case == "override":
        write_session(tmp_path / "data" / "S")
        args.append("margin=lots")
    r = run(args, cwd=tmp_path)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), r.stderr
    assert not (tmp_path / "demos.json").exists()
    assert list(tmp_path.glob(".demos.*")) == []  # no temporary file left either


def test_cli_all_annotations_skipped_is_an_error(tmp_path):
    write_session(tmp_path / "data" / "S", annotations=[(10, 20, "Slide Shell nowhere")])
    r = run(["path=data", "out=demos.json", "quiet=true"], cwd=tmp_path)
    assert r.returncode == 2 and "no demonstrations could be cut" in r.stderr.strip().splitlines()[-1]
    assert not (tmp_path / "demos.json").exists()
