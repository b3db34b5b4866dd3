"""``python -m lfo.render``: clips + an lfo.clips/1 manifest the review app can read."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lfo.core.demonstration import Demonstration
from lfo.sim2d import Sim2D, Table, random_layouts

REPO = Path(__file__).resolve().parents[2]


def _check_manifest(out: Path, n: int, view: str) -> list[dict]:
    import imageio.v2 as imageio

    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["format"] == "lfo.clips/1" and len(manifest["clips"]) == n
    for i, clip in enumerate(manifest["clips"]):
        assert re.fullmatch(r"[A-Za-z0-9._-]+", clip["id"])
        assert clip["layout"] == i and clip["view"] == view and clip["sentence"] == "Slide A toward B"
        frames = [f for f in imageio.get_reader(out / clip["file"])]
        assert len(frames) == clip["frames"] > 1
        demo = Demonstration.from_json(clip["trajectory"])
        assert demo.sim == ("3d" if view == "3d" else demo.sim) and demo.action == "closer"
        assert clip["evaluator"] in (0.0, 0.5, 1.0) and 0.0 <= clip["progress"] <= 1.0
    return manifest["clips"]


@pytest.mark.slow
def test_render_command(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "lfo.render", "task=closer", "n=1", "out=clips", "reward=rules",
                           "width=160", "height=120"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    clips = _check_manifest(tmp_path / "clips", 1, "3d")
    demo = Demonstration.from_json(clips[0]["trajectory"])
    assert len(demo.frames) > 30 and demo.steps and all(s.ok for s in demo.steps)
    assert sorted(p.name for p in (tmp_path / "clips").iterdir()) == ["closer-000-lookahead-continuous.mp4", "manifest.json"]


def test_render_batch_topdown_in_process(tmp_path):
    from lfo.agents import make
    from lfo.evaluate.rules import RuleProgress
    from lfo.pipeline.render import render_batch

    model, sim = RuleProgress("closer"), Sim2D(Table())
    demos = [make("greedy_continuous").perform(l, model, sim, np.random.default_rng(0)) for l in random_layouts(2, 3)]
    render_batch("closer", tmp_path, demos, model, "rules", view="topdown", sim="2d", width=160, height=120,
                 progress_bar=False)
    _check_manifest(tmp_path, 2, "topdown")


def test_bad_render_options_one_line(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "lfo.render", "task=closer", "out=clips", "reward=rules", "view=side"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1 and "view" in proc.stderr
    assert not (tmp_path / "clips").exists()


def test_caption_off_leaves_the_sentence_out(tmp_path):
    """Clips for "which sentence" must not show the answer: caption=False draws no text band."""
    import imageio.v3 as iio

    from lfo.agents import make
    from lfo.evaluate.rules import RuleProgress
    from lfo.pipeline.render import render_batch

    model, sim = RuleProgress("past"), Sim2D(Table())
    demos = [make("greedy_continuous").perform(random_layouts(1, 5)[0], model, sim, np.random.default_rng(0))]
    for name, captions in (("with", True), ("without", False)):
        render_batch("past", tmp_path / name, demos, model, "rules", view="topdown", sim="2d", width=160,
                     height=120, progress_bar=False, captions=captions)
    with_text = iio.imread(next((tmp_path / "with").glob("*.mp4")), index=0).astype(int)
    without = iio.imread(next((tmp_path / "without").glob("*.mp4")), index=0).astype(int)
    band = slice(120 - 28, 120)
    assert np.abs(with_text[band] - without[band]).mean() > 5  # the caption band and its text
    assert np.abs(with_text[:60] - without[:60]).mean() < 3  # the rest of the frame is the same
