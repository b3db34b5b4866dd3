"""``python -m lfo.qsr`` as a real subprocess: output format, overrides, bad input exit 2."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from lfo.core.demonstration import Demonstration, Step, save_trajectories

REPO = Path(__file__).resolve().parents[2]
CARDIR = {"n", "ne", "e", "se", "s", "sw", "w", "nw", "eq"}
QTC = {"-", "0", "+"}


def run(args, cwd):
    env = dict(os.environ, PYTHONPATH=str(REPO))
    return subprocess.run([sys.executable, "-m", "lfo.qsr", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=60)


def validate_qsr(obj, n_frames, argd_labels):
    """Check one lfo.qsr/1 object against ../shared/docs/formats.md."""
    assert obj["format"] == "lfo.qsr/1"
    assert set(obj) == {"format", "index", "params", "cardir", "mos", "argd", "qtccs", "orient", "rcc"}
    assert set(obj["params"]) == {"argd", "mos", "qtc", "orient", "touch"}
    assert set(obj["orient"]) <= {"aligned", "oblique", "diagonal"} and set(obj["rcc"]) <= {"dc", "ec", "po"}
    assert set(obj["params"]["argd"]) == set(argd_labels)
    assert len(obj["cardir"]) == len(obj["argd"]) == len(obj["qtccs"]) == n_frames
    assert set(obj["mos"]) == {"A", "B"}
    assert set(obj["cardir"]) <= CARDIR and set(obj["argd"]) <= set(argd_labels)
    for blk in ("A", "B"):
        assert len(obj["mos"][blk]) == n_frames
        assert obj["mos"][blk][0] is None and set(obj["mos"][blk][1:]) <= {"m", "s"}
    assert obj["qtccs"][0] is None
    for q in obj["qtccs"][1:]:
        parts = q.split(",")
        assert len(parts) == 4 and set(parts) <= QTC


@pytest.fixture()
def trajectories(tmp_path):
    """A captured (frames) toward-slide and a performed (steps) around-slide."""
    frames = [[[-0.6 + 0.01 * t, 0.0, 0.0], [0.0, 0.0, 0.2]] for t in range(46)]
    captured = Demonstration(start=frames[0], action="closer", frames=frames, moving=0)
    steps = [Step(1, (0.3 * math.cos(a), 0.3 * math.sin(a), 0.0)) for a in (0.0, 1.6, 3.2, 4.8, 6.3)]
    performed = Demonstration(start=[[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]], action="around", steps=steps, moving=1)
    path = tmp_path / "traj.json"
    save_trajectories(path, [captured, performed])
    return path, [captured, performed]


def test_prints_valid_lfo_qsr_per_trajectory(trajectories, tmp_path):
    path, demos = trajectories
    sub = tmp_path / "elsewhere"
    sub.mkdir()
    res = run([f"trajectories=../{path.name}"], cwd=sub)  # resolved against the user's cwd
    assert res.returncode == 0, res.stderr
    out = json.loads(res.stdout)
    assert isinstance(out, list) and [o["index"] for o in out] == [0, 1]
    for obj, demo in zip(out, demos):
        validate_qsr(obj, len(demo.poses()), ["close", "near", "far"])
    toward, around = out
    assert set(toward["cardir"]) == {"w"} and set(toward["qtccs"][1:]) == {"-,0,0,0"}
    assert toward["argd"][0] == "far" and toward["argd"][-1] == "close"
    assert set(around["cardir"]) == CARDIR - {"eq"}  # steps interpolated to frames


def test_overrides_and_out_file(trajectories, tmp_path):
    path, demos = trajectories
    dest = tmp_path / "out" / "qsr.json"
    res = run([f"trajectories={path}", "argd.close=1.2", "qtc=0.02", "mos=0.1", "orient.aligned=10", "touch=0.05",
               f"out={dest}"], cwd=tmp_path)
    assert res.returncode == 0, res.stderr
    assert res.stdout == ""
    out = json.loads(dest.read_text())
    assert out[0]["params"] == {"argd": {"close": 1.2, "near": 3.0, "far": 6.0}, "mos": 0.1, "qtc": 0.02,
                                "orient": {"aligned": 10.0, "oblique": 35.0, "diagonal": 45.0}, "touch": 0.05}
    # 0.01 m/frame is below both thresholds now.
    assert set(out[0]["qtccs"][1:]) == {"0,0,0,0"} and set(out[0]["mos"]["A"][1:]) == {"s"}
    validate_qsr(out[1], len(demos[1].poses()), ["close", "near", "far"])


@pytest.mark.parametrize("content, needle", [
    (None, "no such file"),
    ("[{\"start\": [[0, 0, 0], [1, 1", "malformed JSON"),
    ('[{"start": [[NaN, 0, 0], [0.3, 0, 0]]}]', "NaN"),
    ('[{"start": [[0, 0, 0], [0.3, 0, 0]], "frames": []}]', "frames"),
    ('[{"start": [[0, 0, 0], [0.3, 0, 0]], "frames": [[[0, 0, 0], [Infinity, 0, 0]]]}]', "NaN or infinite"),
])
def test_bad_input_exits_2_with_one_line(tmp_path, content, needle):
    path = tmp_path / "bad.json"
    if content is not None:
        path.write_text(content)
    res = run([f"trajectories={path}", "out=result.json"], cwd=tmp_path)
    assert res.returncode == 2
    assert res.stdout == "" and not (tmp_path / "result.json").exists()
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and needle in lines[0], res.stderr


@pytest.mark.parametrize("args, needle", [
    ([], "trajectories=FILE is required"),
    (["argd.close=-1"], "argd.close"),
    (["qtc=fast"], "qtc"),
])
def test_bad_arguments_exit_2(trajectories, tmp_path, args, needle):
    path, _ = trajectories
    res = run(args if not args or args[0].startswith("trajectories") else [f"trajectories={path}", *args], tmp_path)
    assert res.returncode == 2 and needle in res.stderr and len(res.stderr.strip().splitlines()) == 1
