"""``python -m lfo.perform`` end to end: output validates, bad input exits 2 with one line."""

import json
import subprocess
import sys

import numpy as np
import pytest

from lfo.core.demonstration import load_trajectories
from lfo.core.layouts import ConfigSet, Layout, save_configs
from lfo.perform import main as perform_main
from lfo.pipeline.commands import run_command


def run(args, cwd):
    return subprocess.run([sys.executable, "-m", "lfo.perform", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=120)


def run_inproc(args, cwd, monkeypatch, capsys):
    """The same entry point in this process (fast for the error cases): returns (status, stderr)."""
    monkeypatch.chdir(cwd)
    with pytest.raises(SystemExit) as exc:
        raise SystemExit(run_command("perform", perform_main, args))
    return exc.value.code, capsys.readouterr().err


def test_random_layouts_with_rule_reward(tmp_path):
    r = run(["task=next_to", "out=out", "n=3", "seed=1", "reward=rules"], tmp_path)
    assert r.returncode == 0, r.stderr
    demos = load_trajectories(tmp_path / "out" / "trajectories.json")  # validates lfo.trajectory/1
    assert len(demos) == 3
    raw = json.loads((tmp_path / "out" / "trajectories.json").read_text())
    assert all(d["format"] == "lfo.trajectory/1" and d["seconds"] > 0 and d["action"] == "next_to" for d in raw)
    assert all(d.planner == "lookahead-continuous" and d.sim == "2d" and d.steps for d in demos)


def test_configs_file_and_agent_choice(tmp_path):
    blocks = [np.array([[0.1, -0.2, 0.3], [-0.25, 0.05, 0.2]]), np.array([[-0.3, 0.3, 0.0], [0.2, 0.1, 0.1]])]
    save_configs(tmp_path / "c.json", ConfigSet(0.1524, (-0.762, -0.762, 0.762, 0.762),
                                                [Layout(blocks[0], 0), Layout(blocks[1], 1)]))
    r = run(["task=closer", "configs=c.json", "out=o", "agent=lookahead_discrete", "reward=rules"], tmp_path)
    assert r.returncode == 0, r.stderr
    demos = load_trajectories(tmp_path / "o" / "trajectories.json")
    assert [d.moving for d in demos] == [0, 1]
    assert np.allclose(demos[0].start, blocks[0]) and np.allclose(demos[1].start, blocks[1])
    assert all(d.planner == "lookahead-discrete" and d.action == "closer" for d in demos)


@pytest.mark.parametrize("content,needle", [
    ("{not json", "malformed JSON"),
    ('{"format": "lfo.configs/1", "configs": [{"blocks": [[0, 0]]}]}', "blocks"),
    ('{"format": "lfo.configs/1", "configs": []}', "no configs"),
    ('{"format": "lfo.configs/1", "configs": [{"blocks": [[0,0,0],[0.3,0,0]], "moving": 2}]}', "moving"),
])
def test_bad_configs_rejected(tmp_path, content, needle, monkeypatch, capsys):
    (tmp_path / "bad.json").write_text(content)
    code, err = run_inproc(["task=around", "configs=bad.json", "out=o", "reward=rules"], tmp_path, monkeypatch, capsys)
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and needle in lines[0]
    assert not (tmp_path / "o" / "trajectories.json").exists()


def test_missing_model_says_to_train(tmp_path):
    r = run(["task=around", "out=o"], tmp_path)  # a real process: exit status and one line
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "python -m lfo.train task=around" in r.stderr and "reward=rules" in r.stderr


def test_unknown_agent_and_reward(tmp_path, monkeypatch, capsys):
    code, err = run_inproc(["task=around", "out=o", "planner=flying", "reward=rules"], tmp_path, monkeypatch, capsys)
    assert code == 2 and "greedy_continuous" in err
    code, err = run_inproc(["task=around", "out=o", "reward=vibes"], tmp_path, monkeypatch, capsys)
    assert code == 2 and "rules" in err


@pytest.mark.slow  # trains, then steps MuJoCo physics for every move
def test_sim3d_executes_the_plan_in_physics(tmp_path):
    """sim=3d: the same plans slid by the MuJoCo hand; `to` is where physics left the cube."""
    r2 = run(["task=closer", "out=o2", "n=2", "seed=4", "reward=rules"], tmp_path)
    r3 = run(["task=closer", "out=o3", "n=2", "seed=4", "reward=rules", "sim=3d"], tmp_path)
    assert r2.returncode == 0 and r3.returncode == 0, r3.stderr
    plans = load_trajectories(tmp_path / "o2" / "trajectories.json")
    done = load_trajectories(tmp_path / "o3" / "trajectories.json")
    for d2, d3 in zip(plans, done):
        assert d3.sim == "3d" and d3.frames is not None and len(d3.frames) > len(d2.steps)
        assert [s.ok for s in d3.steps] == [s.ok for s in d2.steps]
        last2, last3 = np.array(d2.steps[-1].to), np.array(d3.steps[-1].to)
        assert np.hypot(*(last3[:2] - last2[:2])) < 0.01  # nothing obstructs: within a centimetre
        assert not np.array_equal(last2, last3)  # the pose physics reached, not the plan copied
