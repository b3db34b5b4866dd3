"""A progress model read through several feature views (lfo.models.views): the columns, the max, the fast path."""

from __future__ import annotations

import itertools
import json

import numpy as np
import pytest

from lfo.features import extract
from lfo.features.encode import DISTINCT_SETS, FEATURE_SETS, shared_columns
from lfo.models.encoding import FeatureEncoder
from lfo.models.progress import ProgressModel, ProgressState, train_progress
from lfo.models.views import ViewMax, ViewsEncoder, view_sets
from lfo.utils.errors import InputError
from tests.helpers.handmade import make_demo
from tests.models.conftest import TINY, TINY_DATA, TINY_TRAIN


def _takes(seed: int = 5, n: int = 3) -> tuple[np.ndarray, int]:
    """``n`` hand-made around takes cut to one length, stacked (N, T, 2, 3), the mover 1."""
    takes = [make_demo("around", np.random.default_rng(seed + i), moving=1).frames for i in range(n)]
    t = min(len(f) for f in takes)
    return np.stack([f[:t] for f in takes]), 1


@pytest.mark.parametrize("sub,sup", [(a, b) for a, b in itertools.permutations(FEATURE_SETS, 2)])
def test_a_set_read_from_another_gives_its_own_columns_exactly(sub, sup):
    """Wherever shared_columns finds a set's columns in another's, they hold the same values, whole and
    continued (prev/start); sets that measure the compass differently never share."""
    cols = shared_columns(sub, sup)
    if cols is None:
        return
    poses, moving = _takes()
    assert np.array_equal(extract(poses, moving, feature_set=sup)[..., cols], extract(poses, moving, feature_set=sub))
    prev, start = poses[:, 9], poses[:, 0]
    assert np.array_equal(extract(poses[:, 10:], moving, feature_set=sup, prev=prev, start=start)[..., cols],
                          extract(poses[:, 10:], moving, feature_set=sub, prev=prev, start=start))


def test_which_sets_share_columns():
    assert shared_columns("qual", "qual_reld") == list(range(35))
    assert shared_columns("qual_reld", "qual_reld_orient") is not None
    assert shared_columns("qual", "qual_start") is None  # side, not the table's compass
    assert shared_columns("qual_inv", "qual") is None  # d.cardir measured in B's faces there
    assert shared_columns("qual_reld", "qual") is None  # reld is not in qual


@pytest.mark.parametrize("spec", ["qual+qual_reld", "qual+qual_start", "qual_reld+qual+qual_start", "both+qual",
                                  "both+quant", "quant+both"])
def test_the_views_encoder_is_each_views_encoding_side_by_side(spec):
    poses, moving = _takes()
    sets = view_sets(spec)
    views = [FeatureEncoder(s) for s in sets]
    raws = [v.raw(poses[:2], moving) for v in views]
    for v, r in zip(views, raws):  # a fitted normalisation, so that each view's own is applied
        v.fit([r.reshape(-1, r.shape[-1])])
    enc = ViewsEncoder(views)
    want = np.concatenate([v.encode(poses, moving) for v in views], -1)
    assert enc.dim == want.shape[-1] == sum(len(v.names) for v in views) and enc.feature_set == spec
    assert np.array_equal(enc.encode(poses, moving), want)
    prev, start = poses[:, 9], poses[:, 0]
    tail = np.concatenate([v.encode(poses[:, 10:], moving, prev=prev, start=start) for v in views], -1)
    assert np.array_equal(enc.encode(poses[:, 10:], moving, prev=prev, start=start), tail)
    found = enc.encode_distinct(poses[:, 10:], moving, prev=prev, start=start)
    if any(s not in DISTINCT_SETS for s in sets):
        assert found is None
        return
    rows, index = found
    assert len(np.unique(rows, axis=0)) == len(rows)  # distinct
    assert np.array_equal(rows[index], tail)


def test_bad_view_lists_are_refused():
    with pytest.raises(InputError, match="unknown feature set 'qaul'"):
        view_sets("qual+qaul")
    with pytest.raises(InputError, match="named twice"):
        view_sets("qual+qual")
    with pytest.raises(InputError, match="two views"):
        ViewsEncoder([FeatureEncoder("qual")])


@pytest.fixture(scope="module")
def parts(demos):
    """The views model of ``qual+qual_reld`` and the two models its views are, each trained alone."""
    hyper = {**TINY, "ensemble": 2}
    views, _ = train_progress(demos, "around", "qual+qual_reld", hyper, TINY_TRAIN, TINY_DATA, seed=4,
                              progress_bar=False)
    alone = [train_progress(demos, "around", s, hyper, TINY_TRAIN, TINY_DATA, seed=4, progress_bar=False)[0]
             for s in ("qual", "qual_reld")]
    return views, alone


def test_a_views_model_scores_the_larger_of_its_views(parts, demos):
    views, alone = parts
    assert isinstance(views.net, ViewMax) and views.feature_set == "qual+qual_reld"
    assert views.hyper["ensemble"] == 4 and [v["ensemble"] for v in views.hyper["views"]] == [2, 2]
    got = views.final_progress(demos)
    each = np.stack([m.final_progress(demos) for m in alone])
    assert np.allclose(got, each.max(0), atol=1e-6)
    assert not np.allclose(each[0], each[1], atol=1e-3)  # two different views: the max is not a copy of one


def test_the_gate_table_path_equals_every_frame_through_the_lstm(tiny_views_progress):
    """Batches of the agents' size go through each view's gate table; the result is the dense path's."""
    model = tiny_views_progress
    d = make_demo("around", np.random.default_rng(21), moving=1)
    rng = np.random.default_rng(0)
    segs = d.frames[30] + np.cumsum(rng.normal(0, 0.004, (150, 20, 2, 3)) * np.array([1, 1, 0.05]), 1)
    segs[:, :, 0] = d.frames[30, 0]
    state = model.begin(d.frames[:31], 1)
    assert state.sweep is not None and state.sweep.shape == (1, 2)  # each view sums its own sweep
    fast, after = model.extend(state, segs)  # 3,000 frames: the table path
    whole = model.score_poses(np.concatenate([np.repeat(d.frames[None, :31], 150, 0), segs], 1), 1)[:, -1]
    assert np.allclose(fast, whole, atol=1e-5)
    # one plan for every view's members: the same as each view through its own gate table
    import torch

    prev = np.repeat(d.frames[None, 30], 150, 0)
    rows, index = model.encoder.encode_distinct(segs, 1, prev=prev, start=np.repeat(d.frames[None, 0], 150, 0))
    hc = tuple(t.expand(-1, 150, -1).contiguous() if t.dim() == 3 else t.expand(150, -1).contiguous()
               for t in state.recurrent)
    with torch.inference_mode():
        r = torch.from_numpy(rows)
        states = model.net._states(hc)
        joint = model.net._joint_rows(r, index, states, last_only=True)
        apart = [view.forward_rows(r[:, a:b], index, st, True)
                 for view, (a, b), st in zip(model.net.views, model.net._columns(), states)]
    assert joint is not None
    for (lj, sj), (la, sa) in zip(joint, apart):
        assert torch.allclose(lj, la, atol=1e-5) and all(torch.allclose(x, y, atol=1e-5) for x, y in zip(sj, sa))
    both = ProgressState.gather([after, after], np.array([3, 150 + 7]))
    more, _ = model.extend(both, np.repeat(d.frames[None, 60:70], 2, 0))
    again = model.score_poses(np.concatenate([d.frames[:31], segs[3], d.frames[60:70]]), 1)
    assert more[0] == pytest.approx(again[-1], abs=1e-5)


def test_a_saved_views_model_loads_and_names_its_views(parts, demos, tmp_path):
    views, _ = parts
    views.save(tmp_path / "m")
    cfg = json.loads((tmp_path / "m" / "model.json").read_text())
    assert cfg["feature_set"] == "qual+qual_reld" and [v["feature_set"] for v in cfg["features"]["views"]] == \
        ["qual", "qual_reld"]
    again = ProgressModel.load(tmp_path / "m")
    assert np.array_equal(again.final_progress(demos), views.final_progress(demos))
    cfg["features"]["views"][1]["names"][36] = "reld=elsewhere"  # a view whose layout this lfo does not give
    (tmp_path / "m" / "model.json").write_text(json.dumps(cfg))
    with pytest.raises(InputError, match="column 36 is 'reld=elsewhere'"):
        ProgressModel.load(tmp_path / "m")


def test_a_views_model_is_updated_by_feedback_as_one_model(parts, demos, tmp_path):
    """lfo.models.update fine-tunes through the max: the new version differs, loads, the old stays."""
    from lfo.models.update import update

    views, _ = parts
    folder = views.save(tmp_path / "v1")
    before = (folder / "model.pt").read_bytes()
    own = [d for d in demos if d.action == "around"]
    new = update(folder, own[:2], [d for d in demos if d.action != "around"][:2], tmp_path / "out", epochs=2)
    assert (folder / "model.pt").read_bytes() == before
    updated = ProgressModel.load(new)
    assert updated.version == "v2" and isinstance(updated.net, ViewMax)
    assert not np.allclose(updated.final_progress(demos), views.final_progress(demos))
