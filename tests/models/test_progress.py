"""Progress model API: batched and incremental scoring, persistence, clear errors on bad input."""

import json

import numpy as np
import pytest
import torch

from lfo.core.demonstration import Demonstration, Step
from lfo.models import persistence
from lfo.models.progress import ProgressModel, train_progress
from lfo.utils.errors import InputError
from tests.helpers.handmade import make_demo


def test_progress_is_per_frame_in_unit_interval_and_final_is_the_last(tiny_progress, demos):
    curves = tiny_progress.progress(demos[:3])
    for d, p in zip(demos, curves):
        assert p.shape == (len(d.frames),) and p.min() >= 0 and p.max() <= 1
    assert np.allclose(tiny_progress.final_progress(demos[:3]), [p[-1] for p in curves])


def test_score_poses_batched_equals_one_by_one(tiny_progress, demos):
    batch = np.stack([demos[0].frames[:50], demos[1].frames[:50]])
    both = tiny_progress.score_poses(batch, 0)
    assert both.shape == (2, 50)
    assert np.allclose(both[1], tiny_progress.score_poses(batch[1], 0), atol=1e-5)


@pytest.mark.parametrize("which", ["tiny_progress", "tiny_sweep_progress", "tiny_ensemble_progress",
                                   "tiny_start_progress", "tiny_views_progress"])
def test_begin_extend_equals_scoring_the_whole_sequence(which, request):
    tiny_progress = request.getfixturevalue(which)
    d = make_demo("around", np.random.default_rng(11), moving=1)
    poses = d.frames
    rng = np.random.default_rng(0)
    segs = poses[40:60][None] + rng.normal(0, 0.01, (5, 20, 2, 3)) * np.array([1, 1, 0.1])
    state = tiny_progress.begin(poses[:40], 1)
    end, states = tiny_progress.extend(state, segs)
    full = tiny_progress.score_poses(np.concatenate([np.repeat(poses[None, :40], 5, 0), segs], 1), 1)
    assert np.allclose(end, full[:, -1], atol=1e-5)
    # Extending one selected continuation again equals scoring its whole concatenation.
    more = poses[60:75][None]
    end2, _ = tiny_progress.extend(states.select(3), more)
    whole = tiny_progress.score_poses(np.concatenate([poses[:40], segs[3], poses[60:75]]), 1)
    assert end2[0] == pytest.approx(whole[-1], abs=1e-5)
    # Extending all N states with N continuations at once works as well.
    end3, _ = tiny_progress.extend(states, np.repeat(more, 5, 0))
    assert end3[3] == pytest.approx(end2[0], abs=1e-5)


@pytest.mark.parametrize("which", ["tiny_progress", "tiny_sweep_progress", "tiny_ensemble_progress",
                                   "tiny_start_progress", "tiny_views_progress"])
def test_extend_reads_progress_at_chosen_frames_and_own_lengths(which, request):
    """``at`` reads each continuation at its own frame; ``lengths`` ends each at its own last frame."""
    model = request.getfixturevalue(which)
    d = make_demo("around", np.random.default_rng(12), moving=1)
    poses = d.frames
    lengths = np.array([20, 7, 13, 1])
    segs = np.repeat(poses[None, 40:60], 4, 0).copy()
    for i, n in enumerate(lengths):  # hold the last own pose (what the simulator pads with)
        segs[i, n:] = segs[i, n - 1]
    state = model.begin(poses[:40], 1)
    wholes = [model.score_poses(np.concatenate([poses[:40], segs[i, :n]]), 1) for i, n in enumerate(lengths)]
    read, _ = model.extend(state, segs, at=lengths - 1)
    assert np.allclose(read, [w[-1] for w in wholes], atol=1e-5)
    padded, _ = model.extend(state, segs)  # without 'at', the padded end is read: not the same
    assert not np.allclose(padded[1:3], read[1:3], atol=1e-3)
    exact, states = model.extend(state, segs, lengths=lengths)
    assert np.allclose(exact, read, atol=1e-5)
    assert np.array_equal(states.frames, 40 + lengths) and np.allclose(states.last, segs[np.arange(4), lengths - 1])
    # The states are those after each continuation's own last frame: extending one goes on from there.
    more = poses[60:70][None]
    again, _ = model.extend(states.select(1), more)
    whole = model.score_poses(np.concatenate([poses[:40], segs[1, :7], more[0]]), 1)
    assert again[0] == pytest.approx(whole[-1], abs=1e-5)
    with pytest.raises(InputError, match="'at' must be 4 frame indices in 0..19"):
        model.extend(state, segs, at=np.array([0, 1, 2, 20]))
    with pytest.raises(InputError, match="not both"):
        model.extend(state, segs, at=lengths - 1, lengths=lengths)


@pytest.mark.parametrize("which", ["tiny_ensemble_progress", "tiny_start_progress", "tiny_views_progress"])
def test_gathered_states_continue_each_prefix(which, request):
    """States of several prefixes (here with different first frames) laid end to end extend as each
    would on its own, and as the whole sequence scores."""
    model = request.getfixturevalue(which)
    d = make_demo("around", np.random.default_rng(13), moving=1)
    a, b = model.begin(d.frames[10:30], 1), model.begin(d.frames[:45], 1)
    segs = np.stack([d.frames[45:60]] * 3)
    both = type(a).gather([a, b], np.array([1, 0, 1]))
    assert len(both) == 3 and both.frames.tolist() == [45, 20, 45]
    got, _ = model.extend(both, segs)
    alone_a, _ = model.extend(a, segs[:1])
    alone_b, _ = model.extend(b, segs[:1])
    assert np.allclose(got, [alone_b[0], alone_a[0], alone_b[0]], atol=1e-5)
    whole_a = model.score_poses(np.concatenate([d.frames[10:30], segs[0]]), 1)
    assert alone_a[0] == pytest.approx(whole_a[-1], abs=1e-5)


def test_dense_and_sparse_steps_score_alike(tiny_progress):
    """A performed trajectory (steps) is scored on its interpolated frames, as a capture would be."""
    start = np.array([[0.4, 0.0, 0.0], [0.0, 0.0, 0.0]])
    steps = [Step(0, (0.3, 0.2, 0.1)), Step(0, (0.0, 0.3, 0.2))]
    performed = Demonstration(start=start, steps=steps, action="around")
    captured = Demonstration(start=start, frames=performed.poses(speed=tiny_progress.speed), action="around")
    assert np.allclose(tiny_progress.progress([performed])[0], tiny_progress.progress([captured])[0])


def test_a_model_measured_from_the_start_scores_a_turned_take_as_the_take(tiny_start_progress, tiny_progress,
                                                                         demos):
    """``qual_start`` rows do not change when the scene is turned and shifted, so neither does the
    progress, whole or continued from a prefix (the agents' path); the compass set's does change."""
    from lfo.models.datasets import rigid_transform

    moved_compass = 0
    for d in demos[:4]:
        p = d.poses()
        q = rigid_transform(p, 2.1, np.array([0.05, -0.08]), False, p[0, 1 - d.moving, :2])
        whole = tiny_start_progress.score_poses(p, d.moving)
        assert np.array_equal(tiny_start_progress.score_poses(q, d.moving), whole)
        k = len(q) // 2
        got, _ = tiny_start_progress.extend(tiny_start_progress.begin(q[:k], d.moving), q[None, k:])
        assert got[0] == pytest.approx(whole[-1], abs=1e-5)
        compass = tiny_progress.score_poses(p, d.moving)
        moved_compass += not np.allclose(tiny_progress.score_poses(q, d.moving), compass)
    assert moved_compass > 0


@pytest.mark.parametrize("which", ["tiny_progress", "tiny_sweep_progress", "tiny_ensemble_progress",
                                   "tiny_start_progress", "tiny_views_progress"])
def test_save_load_round_trip_gives_the_same_scores(which, demos, tmp_path, request):
    tiny_progress = request.getfixturevalue(which)
    tiny_progress.save(tmp_path / "m")
    cfg = json.loads((tmp_path / "m" / "model.json").read_text())
    assert cfg["format"] == "lfo.progress/1" and cfg["version"] == "v1" and cfg["action"] == "around"
    assert len(cfg["features"]["names"]) == tiny_progress.encoder.dim
    for view in cfg["features"].get("views", [cfg["features"]]):  # a views model: each view's own normalisation
        assert len(view["names"]) == len(view["mean"]) == len(view["scale"])
    again = ProgressModel.load(tmp_path / "m")
    assert again.action == "around" and again.version == "v1" and again.block_size == tiny_progress.block_size
    assert np.allclose(again.final_progress(demos), tiny_progress.final_progress(demos))


def _saved(model, tmp_path):
    folder = model.save(tmp_path / "m")
    return folder, json.loads((folder / "model.json").read_text())


def test_mismatched_feature_layout_says_what_differs(tiny_progress, tmp_path):
    folder, cfg = _saved(tiny_progress, tmp_path)
    cfg["features"]["names"][2] = "m.something_else"
    (folder / "model.json").write_text(json.dumps(cfg))
    with pytest.raises(InputError, match=r"column 2 is 'm.something_else' in the model"):
        ProgressModel.load(folder)
    cfg["features"]["names"] = cfg["features"]["names"][:-1]
    (folder / "model.json").write_text(json.dumps(cfg))
    with pytest.raises(InputError, match="expects .* columns, lfo.features gives"):
        ProgressModel.load(folder)


def test_mismatched_format_and_weights_are_named(tiny_progress, tiny_classifier, tmp_path):
    folder, cfg = _saved(tiny_progress, tmp_path)
    cfg["hyper"]["hidden"] = 32
    (folder / "model.json").write_text(json.dumps(cfg))
    with pytest.raises(InputError, match="shape mismatch lstm"):
        ProgressModel.load(folder)
    tiny_classifier.save(tmp_path / "c")
    with pytest.raises(InputError, match="'lfo.classifier/1', expected 'lfo.progress/1'"):
        ProgressModel.load(tmp_path / "c")
    with pytest.raises(InputError, match="not a model folder"):
        ProgressModel.load(tmp_path / "nothing")


def test_weights_are_a_plain_state_dict(tiny_progress, tmp_path):
    folder, _ = _saved(tiny_progress, tmp_path)
    state = torch.load(folder / "model.pt", weights_only=True)
    assert all(isinstance(v, torch.Tensor) for v in state.values())


def test_bad_inputs_give_clear_errors(tiny_progress):
    empty = Demonstration(start=np.zeros((2, 3)), steps=[])
    with pytest.raises(InputError, match="trajectory 0: empty trajectory"):
        tiny_progress.progress([empty])
    with pytest.raises(InputError, match="empty"):
        tiny_progress.score_poses(np.zeros((0, 2, 3)), 0)
    nan = np.zeros((10, 2, 3))
    nan[4, 0, 1] = np.nan
    with pytest.raises(InputError, match="NaN"):
        tiny_progress.score_poses(nan, 0)
    with pytest.raises(InputError, match="NaN"):
        tiny_progress.extend(tiny_progress.begin(np.zeros((3, 2, 3)), 0), nan[None])
    with pytest.raises(InputError, match="moving"):
        tiny_progress.score_poses(np.zeros((10, 2, 3)), 2)
    with pytest.raises(InputError, match="unknown action 'sideways'"):
        train_progress([make_demo("closer", np.random.default_rng(0))], "sideways")
    with pytest.raises(InputError, match="no demonstrations of 'past'"):
        train_progress([make_demo("closer", np.random.default_rng(0))], "past")


def test_latest_model_dir_prefers_the_newest_update(tiny_progress, tmp_path):
    tiny_progress.save(tmp_path / "progress")
    assert persistence.latest_model_dir(tmp_path / "progress") == tmp_path / "progress"
    tiny_progress.version = "v2"
    tiny_progress.save(tmp_path / "progress" / "v2")
    tiny_progress.version = "v1"
    assert persistence.latest_model_dir(tmp_path / "progress") == tmp_path / "progress" / "v2"


def test_the_sweep_input_is_the_net_number_of_sectors_gone_round():
    """Three sectors clockwise then three back: the net sweep (and the LSTM's extra input) returns to 0."""
    from lfo.models.progress import ProgressNet

    net = ProgressNet(4, hidden=3, sweep=(1, 2))  # column 1 = d.cardir=cw, column 2 = d.cardir=ccw
    x = torch.zeros(1, 8, 4)
    x[0, 1:4, 1] = 1.0
    x[0, 4:7, 2] = 1.0
    _, (h, c, s) = net(x)
    assert float(s[0]) == 0.0
    _, (_, _, s_half) = net(x[:, :4])
    assert float(s_half[0]) == 3.0
    _, (_, _, s_cont) = net(x[:, 4:], (h, c, s_half))  # carried in the recurrent state
    assert float(s_cont[0]) == 0.0
    with pytest.raises(InputError, match="d.cardir"):
        from lfo.models.progress import sweep_columns

        sweep_columns(["a", "b"], True)


def test_an_ensemble_scores_the_mean_progress_of_members_trained_apart(tiny_ensemble_progress, demos):
    from lfo.models.progress import ProgressEnsemble, ProgressNet

    net = tiny_ensemble_progress.net
    assert isinstance(net, ProgressEnsemble) and len(net.members) == 3
    assert all(isinstance(m, ProgressNet) for m in net.members)
    assert len(tiny_ensemble_progress.info["members"]) == 3
    w = [m.lstm.weight_hh_l0.detach() for m in net.members]
    assert not torch.allclose(w[0], w[1]) and not torch.allclose(w[1], w[2])
    poses = demos[0].frames
    x = torch.from_numpy(tiny_ensemble_progress.encoder.encode(poses[None], demos[0].moving).astype(np.float32))
    with torch.inference_mode():
        each = torch.stack([torch.sigmoid(m(x)[0]) for m in net.members]).mean(0).numpy()[0]
    assert np.allclose(tiny_ensemble_progress.score_poses(poses, demos[0].moving), each, atol=1e-5)
    # The recurrent state holds every member's h and c side by side.
    state = tiny_ensemble_progress.begin(poses[:10], demos[0].moving)
    assert state.h.shape[-1] == 3 * net.members[0].lstm.hidden_size and state.sweep is not None


def test_one_member_is_a_plain_network(tiny_progress):
    from lfo.models.progress import ProgressNet

    assert type(tiny_progress.net) is ProgressNet and "members" not in tiny_progress.info


def test_ensemble_size_is_a_count_or_a_table_by_action():
    from lfo.models.progress import ensemble_size

    assert ensemble_size(3, "past") == 3
    assert ensemble_size({"past": 5, "default": 2}, "past") == 5
    assert ensemble_size({"past": 5, "default": 2}, "closer") == 2
    assert ensemble_size({"toward": 4}, "closer") == 4 and ensemble_size({"toward": 4}, "away") == 1
    assert ensemble_size({"away": [2, 1], "default": 3}, "away", views=2) == [2, 1]  # one count per view
    assert ensemble_size({"away": [2, 1], "default": 3}, "past", views=2) == [3, 3]
    with pytest.raises(InputError, match="2 counts for a feature set of 1 view"):
        ensemble_size({"away": [2, 1]}, "away")
    for bad in (0, "three", {"past": 0}):
        with pytest.raises(InputError, match="ensemble"):
            ensemble_size(bad, "past")


def test_the_model_config_has_sections_and_refuses_unknown_keys():
    from lfo.models.config import ClassifierConfig, model_config

    cfg = model_config({"network": {"ensemble": {"past": 3, "default": 1}, "sweep": ["around"]},
                        "augmentation": {"departures": ["past"]}, "classifier": {"hidden": 32, "ensemble": 2}})
    assert cfg.network.ensemble == {"past": 3, "default": 1} and cfg.augmentation.departures == ["past"]
    assert cfg.classifier == ClassifierConfig(hidden=32, ensemble=2) and cfg.network.hidden == 64  # the rest: defaults
    with pytest.raises(InputError, match="hiden"):
        model_config({"network": {"hiden": 3}})
    with pytest.raises(InputError, match="sweeep"):
        model_config({"sweeep": True})


def test_flat_model_overrides_of_earlier_releases_find_their_section():
    from lfo.pipeline.commands import upgrade_overrides

    argv, notes = upgrade_overrides("train", ["task=toward", "model.hidden=8", "model.classifier_ensemble=2",
                                              "model.rigid=0", "model.layers=2", "model.network.lr=1"])
    assert argv == ["task=closer", "model.network.hidden=8", "model.classifier.ensemble=2", "model.augmentation.rigid=0",
                    "model.network.layers=2", "model.classifier.layers=2", "model.network.lr=1"]
    assert len(notes) == 4