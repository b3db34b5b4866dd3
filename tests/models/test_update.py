"""update(): fine-tuning from rated trajectories makes a new version folder and keeps the old."""

import json

import numpy as np
import pytest

from lfo.models.progress import ProgressModel
from lfo.models.update import update
from lfo.utils.errors import InputError
from tests.helpers.handmade import make_demo


@pytest.mark.parametrize("which", ["tiny_progress", "tiny_sweep_progress", "tiny_ensemble_progress"])
def test_update_writes_v2_then_v3_and_leaves_the_old_model_untouched(which, tmp_path, request):
    tiny_progress = request.getfixturevalue(which)
    v1 = tiny_progress.save(tmp_path / "progress")
    before = {p.name: p.read_bytes() for p in v1.iterdir() if p.is_file()}
    rng = np.random.default_rng(7)
    pos = [make_demo("around", rng) for _ in range(2)]
    neg = [make_demo("closer", rng), make_demo("past", rng)]
    old_pos, old_neg = ProgressModel.load(v1).final_progress(pos), ProgressModel.load(v1).final_progress(neg)
    v2 = update(v1, pos, neg, tmp_path / "progress", epochs=4, lr=3e-3)
    assert v2 == tmp_path / "progress" / "v2"
    assert {p.name: p.read_bytes() for p in v1.iterdir() if p.is_file()} == before
    new = ProgressModel.load(v2)
    cfg = json.loads((v2 / "model.json").read_text())
    assert new.version == "v2" and cfg["info"]["parent"] == "v1" and cfg["info"]["positives"] == 2
    # Fine-tuning on the ratings separates the positives from the negatives more than before.
    gap_before = old_pos.mean() - old_neg.mean()
    gap_after = new.final_progress(pos).mean() - new.final_progress(neg).mean()
    assert gap_after > gap_before + 0.03
    v3 = update(v2, pos, [], tmp_path / "progress", epochs=1)
    assert v3.name == "v3" and ProgressModel.load(v3).version == "v3" and (v2 / "model.pt").is_file()


def test_update_without_ratings_is_refused(tiny_progress, tmp_path):
    folder = tiny_progress.save(tmp_path / "m")
    with pytest.raises(InputError, match="at least one rated"):
        update(folder, [], [], tmp_path / "out")


def test_a_performed_trajectory_ramps_to_one_at_its_last_frame_at_the_models_speed():
    """Agent output (steps, no span) is interpolated at the model's speed; its ramp must end there."""
    from lfo.core.demonstration import Demonstration, Step
    from lfo.models.update import rated_sequences

    start = np.array([[0.0, 0.0, 0.0], [0.4, 0.0, 0.0]])
    d = Demonstration(start=start, action="closer", moving=0,
                      steps=[Step(0, (0.2, 0.0, 0.0)), Step(0, (0.25, 0.05, 0.0))])
    for speed in (0.05, 0.4):  # slower and faster than the default speed
        (seq,) = rated_sequences([d], [], speed)
        assert len(seq.target) == len(d.poses(speed=speed))
        assert seq.target[-1] == 1.0 and seq.target[0] == 0.0 and np.all(np.diff(seq.target) >= 0)


def test_grade_levels_are_linear_by_default_and_pass_through_the_success_knot():
    """Without a knot a grade g is pulled to g / full_at (capped at 1); with ``success=(7, 0.8)`` the
    grade people call a success lands on 0.8, the level the takes count as done, and the map stays
    monotone and piecewise linear on either side of the knot."""
    from lfo.models.update import grade_levels

    assert grade_levels([0, 5, 10, 12]) == pytest.approx([0.0, 0.5, 1.0, 1.0])
    assert grade_levels([4, 8], full_at=8) == pytest.approx([0.5, 1.0])
    knot = grade_levels([0, 3.5, 7, 8.5, 10], success=(7, 0.8))
    assert knot == pytest.approx([0.0, 0.4, 0.8, 0.9, 1.0])
    grid = grade_levels(np.linspace(0, 10, 41), success=(7, 0.8))
    assert np.all(np.diff(grid) > 0)
    assert grade_levels([7], success=(7, 0.8))[0] > grade_levels([7])[0]  # the knot raises a 7 above 0.7
