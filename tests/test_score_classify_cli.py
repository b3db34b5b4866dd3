"""``python -m lfo.score`` and ``python -m lfo.classify`` as a user runs them (subprocesses)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from lfo.core.demonstration import Demonstration, Step, save_trajectories
from tests.helpers.handmade import make_demos

pytestmark = pytest.mark.slow  # each case starts a Python with torch (a few seconds)

TINY = {"hidden": 16, "ensemble": 1, "sweep": False}
TINY_CLF = {"hidden": 16, "ensemble": 1}
TINY_TRAIN = {"max_epochs": 2, "batches_per_epoch": 3, "patience": 2}


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    """A user's folder with artifacts/around/{progress,classifier} and a trajectories file."""
    import torch

    from lfo.models.classifier import train_classifier
    from lfo.models.progress import train_progress

    torch.set_num_threads(1)
    root = tmp_path_factory.mktemp("user")
    demos = make_demos(3, seed=5)
    model, _ = train_progress(demos, "around", "both", TINY, TINY_TRAIN, {"warps": []}, progress_bar=False)
    model.save(root / "artifacts" / "around" / "progress")
    clf, _ = train_classifier(demos, "both", TINY_CLF, TINY_TRAIN, {"warps": []}, progress_bar=False)
    clf.save(root / "artifacts" / "around" / "classifier")
    performed = Demonstration(start=np.array([[0.4, 0.0, 0.0], [0.0, 0.0, 0.0]]), action="around", sim="2d",
                              steps=[Step(0, (0.3, 0.3, 0.1)), Step(0, (9.0, 9.0, 0.0), ok=False), Step(0, (-0.3, 0.3, 0.2))])
    save_trajectories(root / "trajs.json", demos[:2] + [performed])
    return root


def run(args, cwd):
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    return subprocess.run([sys.executable, "-m", *args], cwd=cwd, capture_output=True, text=True, timeout=120, env=env)


def test_score_writes_lfo_scores_per_step_and_per_frame(workdir):
    r = run(["lfo.score", "task=around", "trajectories=trajs.json", "out=scores.json"], workdir)
    assert r.returncode == 0, r.stderr
    out = json.loads((workdir / "scores.json").read_text())
    assert out["format"] == "lfo.scores/1" and out["action"] == "around" and len(out["scores"]) == 3
    captured, performed = out["scores"][0], out["scores"][2]
    assert performed["index"] == 2 and len(performed["progress"]) == 3  # one value per step (refused kept)
    assert performed["progress"][1] == performed["progress"][0]  # a refused step changes nothing
    assert performed["final_progress"] == pytest.approx(performed["progress"][-1])
    assert len(captured["progress"]) > 50 and all(0 <= v <= 1 for v in captured["progress"])


def test_score_prints_to_stdout_and_reads_an_artifacts_folder(workdir):
    r = run(["lfo.score", "task=around", f"trajectories={workdir / 'trajs.json'}",
             f"artifacts={workdir / 'artifacts' / 'around'}"], workdir.parent)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["format"] == "lfo.scores/1"


def test_classify_gives_an_action_and_probabilities_per_trajectory(workdir):
    r = run(["lfo.classify", "trajectories=trajs.json"], workdir)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["classes"] == ["closer", "away", "next_to", "past", "around", "none"]
    assert len(out["predictions"]) == 3
    for p in out["predictions"]:
        assert p["action"] in out["classes"] and sum(p["probabilities"].values()) == pytest.approx(1, abs=1e-4)
    # the rule gate (the default): no probability on an action the trajectory's rule grades 0
    from lfo.core.actions import ACTIONS
    from lfo.core.demonstration import load_trajectories
    from lfo.evaluate.rule_gate import grades_by_action

    assert out["rule_gate"] is True
    grades = grades_by_action(load_trajectories(workdir / "trajs.json"))
    for p, row in zip(out["predictions"], grades):
        if row.any():
            assert all(p["probabilities"][a] == 0 for a, g in zip(ACTIONS, row) if g == 0)
    assert (grades == 0).any() and grades.any(1).all(), "the file holds takes the gate acts on"


@pytest.mark.parametrize("args, message", [
    (["lfo.score", "task=sideways", "trajectories=trajs.json"], "unknown action 'sideways'"),
    (["lfo.score", "task=toward", "trajectories=trajs.json"], "no progress model here"),
    (["lfo.classify", "trajectories=missing.json"], "missing.json: no such file"),
    (["lfo.score", "task=around", "trajectories=nan.json"], "NaN"),
    (["lfo.score", "task=around", "trajectories=empty.json"], "empty trajectory"),
])
def test_bad_input_exits_2_with_one_line(workdir, args, message):
    (workdir / "nan.json").write_text('[{"start": [[0, 0, 0], [NaN, 0, 0]], "steps": []}]')
    (workdir / "empty.json").write_text('[{"start": [[0, 0, 0], [0.3, 0, 0]], "steps": []}]')
    r = run(args, workdir)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], r.stderr
    assert not (workdir / "out.json").exists()
