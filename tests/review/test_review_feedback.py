"""The feedback loop on a small synthetic set with simulated grades (``python -m lfo.feedback``)."""

from __future__ import annotations

import os

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "osmesa")

pytestmark = pytest.mark.slow


def ring_demo(sweep: float, rng):
    """Slide A along a circle around B through ``sweep`` radians (2 pi = all the way around)."""
    from lfo.core.actions import sentence_for
    from lfo.core.demonstration import Demonstration, Step

    b = rng.uniform(-0.2, 0.2, size=2)
    a0, r = rng.uniform(-np.pi, np.pi), 0.35
    start = np.array([[b[0] + r * np.cos(a0), b[1] + r * np.sin(a0), 0.0], [b[0], b[1], 0.0]])
    steps = [Step(0, (float(b[0] + r * np.cos(a0 + sweep * k / 6)), float(b[1] + r * np.sin(a0 + sweep * k / 6)), 0.0))
             for k in range(1, 7)]
    return Demonstration(start=start, action="around", sentence=sentence_for("around"), steps=steps,
                         planner="greedy-continuous", sim="2d")


def write_clips(folder, demos, version):
    """The rated clips: tiny top-down MP4s and an lfo.clips/1 manifest (what lfo.render writes)."""
    from lfo.review.sample import draw_frame
    from lfo.utils.atomic import write_json
    from lfo.utils.video import write_mp4

    folder.mkdir(parents=True)
    clips = []
    for i, d in enumerate(demos):
        cid = f"around-{i:03d}-greedy-continuous-{version}"
        poses = d.poses()
        write_mp4(folder / f"{cid}.mp4", (draw_frame(poses[j], 32) for j in np.linspace(0, len(poses) - 1, 6).astype(int)))
        clips.append({"id": cid, "file": f"{cid}.mp4", "action": "around", "sentence": d.sentence, "layout": i,
                      "agent": "greedy-continuous", "model_version": version, "view": "topdown", "frames": 6,
                      "trajectory": d.to_json()})
    write_json(folder / "manifest.json", {"format": "lfo.clips/1", "clips": clips})


@pytest.mark.parametrize("objective", ["grades", "thresholds"])
def test_feedback_makes_a_better_new_version_and_queues_the_ab_experiment(tmp_path, capsys, objective):
    import torch

    from lfo.evaluate.agreement import correlation as spearman
    from lfo.feedback import main
    from lfo.models.progress import ProgressModel, train_progress
    from lfo.pipeline.commands import run_command
    from lfo.review.store import Store

    torch.set_num_threads(1)
    rng = np.random.default_rng(0)
    sweeps = np.linspace(0, 2 * np.pi, 8)
    demos = [ring_demo(s, rng) for s in sweeps]
    truth = 10 * sweeps / (2 * np.pi)  # how far around: what the simulated raters grade

    # the old model: barely trained, it does not tell a full circle from a standstill
    artifacts = tmp_path / "artifacts" / "around"
    old, _ = train_progress(demos, "around", hyper={"hidden": 16, "ensemble": 1}, train_cfg={"max_epochs": 1},
                            progress_bar=False)
    old.save(artifacts / "progress")
    old_weights = (artifacts / "progress" / "model.pt").read_bytes()

    # a rating session: two simulated raters grade every clip (noise +-1), one marks a bad step
    write_clips(tmp_path / "clips", demos, "v1")
    db = tmp_path / "review.sqlite"
    store = Store(db)
    store.ensure_default_experiments(store.add_manifest(tmp_path / "clips"))
    exp = store.experiment("grade")
    for k, name in enumerate(("sim-rater-1", "sim-rater-2")):
        rater = store.add_rater(name)
        for i, g in enumerate(truth):
            grade = int(np.clip(round(g + rng.integers(-1, 2)), 0, 10))
            store.submit(rater, exp, clip=f"around-{i:03d}-greedy-continuous-v1", grade=grade, comment="simulated",
                         wrong_step=2 if (k == 0 and i == 1) else None)
    store.close()

    code = run_command("feedback", main, [
        "task=around", f"db={db}", f"artifacts={artifacts}", "epochs=8", "planner=greedy_continuous",
        "time_budget=0.3", "sim=2d", "width=48", "height=32", "inset=false", f"objective={objective}"])
    assert code == 0
    out = capsys.readouterr().out
    assert "queued" in out and "ab-around-v1-vs-v2" in out
    assert ("8 graded clips learnt by their grades (1 marked steps" in out) == (objective == "grades"), out

    # a new version beside the old one, which is untouched
    assert (artifacts / "progress" / "model.pt").read_bytes() == old_weights
    new = ProgressModel.load(artifacts / "progress" / "v2")
    assert new.version == "v2" and new.info.get("objective", "thresholds") == objective
    s = Store(db)
    mean = [np.mean([r["grade"] for r in s.answer_rows() if r["kind"] == "grade" and r["clip_a"] == c])
            for c in (f"around-{i:03d}-greedy-continuous-v1" for i in range(len(demos)))]
    rho_old = spearman(ProgressModel.load(artifacts / "progress").final_progress(demos), mean)["rho"]
    rho_new = spearman(new.final_progress(demos), mean)["rho"]
    print(f"Spearman with mean human grades: old {rho_old:.2f}, new {rho_new:.2f}")
    assert rho_new > rho_old + 0.1, (rho_old, rho_new)

    # the A/B experiment old vs new, same layouts, with playable new clips
    ab = s.experiment("ab-around-v1-vs-v2")
    queue = s.queue(s.add_rater("next-rater"), ab)
    assert len(queue) == len(demos)
    for q in queue:
        a, b = s.clip(q.clip_a), s.clip(q.clip_b)
        assert (a["model_version"], b["model_version"]) == ("v1", "v2") and a["layout"] == b["layout"]
        assert s.clip_file(b["id"]).stat().st_size > 0
    assert s.integrity_check() == "ok"


def test_feedback_refuses_a_missing_database(tmp_path, capsys):
    from lfo.feedback import main
    from lfo.pipeline.commands import run_command

    with pytest.raises(SystemExit) as exc:
        run_command("feedback", main, ["task=around", f"db={tmp_path / 'nope.sqlite'}"])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no review database" in err[0]
