"""extract(): shapes, dtypes, continuation with prev, batch == loop, one-hot structure, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo.core.demonstration import Step, interpolate_steps
from lfo.features import (
    FEATURE_SETS,
    QSRParams,
    extract,
    extract_distinct,
    feature_names,
    qualitative_names,
    quantitative,
)
from lfo.features.encode import DISTINCT_SETS
from lfo.features.qsr import relations
from lfo.utils.errors import InputError


def random_walks(n, t, seed=0):
    """Two blocks random-walking on the table, with yaw drift: (n, t, 2, 3)."""
    rng = np.random.default_rng(seed)
    start = rng.uniform(-0.5, 0.5, (n, 1, 2, 3))
    steps = rng.normal(0, [0.008, 0.008, 0.02], (n, t, 2, 3)) * rng.uniform(0, 1, (n, 1, 2, 1))
    return start + np.cumsum(steps, axis=1)


@pytest.mark.parametrize("feature_set", FEATURE_SETS)
def test_shapes_dtypes_and_names(feature_set):
    poses = random_walks(4, 30)
    names = feature_names(feature_set)
    assert len(names) == len(set(names))
    one = extract(poses[0], 0, feature_set=feature_set)
    batch = extract(poses, 1, feature_set=feature_set)
    assert one.dtype == np.float32 and one.shape == (30, len(names))
    assert batch.dtype == np.float32 and batch.shape == (4, 30, len(names))
    assert np.all(np.isfinite(batch))


def test_both_is_quant_then_qual():
    poses = random_walks(2, 25, seed=1)
    both = extract(poses, 0)
    nq = len(feature_names("quant"))
    np.testing.assert_array_equal(both[..., :nq], extract(poses, 0, feature_set="quant"))
    np.testing.assert_array_equal(both[..., nq:], extract(poses, 0, feature_set="qual"))
    assert feature_names("both") == feature_names("quant") + feature_names("qual")


@pytest.mark.parametrize("feature_set", FEATURE_SETS)
@pytest.mark.parametrize("cut", [1, 17, 39])
def test_prev_continuation_equals_the_whole_sequence_exactly(feature_set, cut):
    poses = random_walks(1, 40, seed=cut)[0]
    a, b = poses[:cut], poses[cut:]
    full = extract(poses, 1, feature_set=feature_set)
    tail = extract(b, 1, feature_set=feature_set, prev=a[-1], start=a[0])  # start: the sets measured from it
    np.testing.assert_array_equal(full[cut:], tail)
    head = extract(a, 1, feature_set=feature_set)
    np.testing.assert_array_equal(full[:cut], head)


def test_prev_continuation_batched_with_per_sequence_movers():
    poses = random_walks(6, 50, seed=7)
    moving = np.array([0, 1, 1, 0, 1, 0])
    full = extract(poses, moving)
    tail = extract(poses[:, 20:], moving, prev=poses[:, 19])
    np.testing.assert_array_equal(full[:, 20:], tail)


def test_batch_equals_loop():
    poses = random_walks(5, 33, seed=3)
    moving = np.array([1, 0, 0, 1, 1])
    params = QSRParams(argd={"touching": 1.1, "close": 2.0, "far": 5.0}, mos=0.003, qtc=0.002)
    batch = extract(poses, moving, block_size=0.15, params=params)
    loop = np.stack([extract(p, int(m), block_size=0.15, params=params) for p, m in zip(poses, moving)])
    np.testing.assert_array_equal(batch, loop)
    assert batch.shape[-1] == len(feature_names("both", params))
    assert "argd=touching" in feature_names("both", params)


@pytest.mark.parametrize("with_prev", [False, True])
def test_distinct_rows_rebuild_the_qualitative_features(with_prev):
    """extract_distinct gives each distinct row once and every frame's row: rows[index] == extract(qual)."""
    poses = random_walks(40, 25, seed=8)
    poses[:10] = poses[0]  # repeated sequences and a static pair share rows
    poses[10:15, :, 1] = poses[10:15, :1, 1]
    moving = np.arange(40) % 2
    params = QSRParams(argd={"touching": 1.1, "close": 2.0, "far": 5.0})
    prev = poses[:, 0] if with_prev else None
    dense = extract(poses[:, 1:], moving, block_size=0.05, feature_set="qual", params=params, prev=prev)
    rows, index = extract_distinct(poses[:, 1:], moving, block_size=0.05, params=params, prev=prev)
    assert index.shape == (40, 24) and rows.dtype == np.float32
    np.testing.assert_array_equal(rows[index], dense)
    assert len(rows) == len(np.unique(dense.reshape(-1, dense.shape[-1]), axis=0))  # each row once
    one_rows, one_index = extract_distinct(poses[3, :1], 1)  # a single frame, no previous one
    np.testing.assert_array_equal(one_rows[one_index], extract(poses[3, :1], 1, feature_set="qual"))


def test_one_hot_groups_and_first_frame():
    poses = random_walks(3, 60, seed=4)
    names = qualitative_names()
    qual = extract(poses, 0, feature_set="qual")
    groups = {}
    for j, n in enumerate(names):
        groups.setdefault(n.split("=")[0], []).append(j)
    assert set(groups) == {"cardir", "argd", "mos.A", "mos.B", "qtc.q1", "qtc.q2", "qtc.q4", "qtc.q5",
                           "d.cardir", "d.argd"}
    for g, cols in groups.items():
        sums = qual[..., cols].sum(-1)
        assert set(np.unique(qual[..., cols])) <= {0.0, 1.0}
        assert np.all(sums[:, 1:] == 1), g  # exactly one hot where defined
        assert np.all(sums[:, 0] == (1 if g in ("cardir", "argd") else 0)), g  # no previous frame
    # With the previous frame given, frame 0 is defined too.
    cont = extract(poses[:, 1:], 0, feature_set="qual", prev=poses[:, 0])
    assert np.all(cont.sum(-1) == len(groups))


def test_qualitative_columns_agree_with_relations():
    """The one-hot columns encode exactly what lfo.qsr prints."""
    t = np.linspace(0, 2 * math.pi, 90)
    poses = np.zeros((90, 2, 3))
    poses[:, 1, :2] = 0.35 * np.stack([np.cos(t), np.sin(t)], 1) * np.linspace(1.5, 0.5, 90)[:, None]
    rel = relations(poses, moving=1, block_size=0.1524)
    qual = extract(poses, 1, feature_set="qual")
    names = np.array(qualitative_names())
    hot = [names[row > 0].tolist() for row in qual]
    assert [h[0] for h in hot] == [f"cardir={c}" for c in rel["cardir"]]
    assert [h[1] for h in hot] == [f"argd={c}" for c in rel["argd"]]
    qtc = [",".join(x.split("=")[1] for x in h[4:8]) for h in hot[1:]]
    assert qtc == rel["qtccs"][1:]
    assert [h[2] for h in hot[1:]] == [f"mos.A={c}" for c in rel["mos"]["A"][1:]]
    # Counter-clockwise circling: every cardir change is ccw, and it changes at least 7 times.
    d_cardir = [h[8] for h in hot[1:]]
    assert set(d_cardir) == {"d.cardir=same", "d.cardir=ccw"} and d_cardir.count("d.cardir=ccw") >= 7
    d_argd = [h[9] for h in hot[1:]]
    assert "d.argd=closer" in d_argd and "d.argd=farther" not in d_argd


def test_performed_steps_and_degenerate_poses_are_finite():
    poses = interpolate_steps([[0.0, 0.0, 0.0], [0.3, 0.0, 0.2]], [Step(0, (0.3, 0.0, 0.0))])
    out = extract(poses, 0)  # the mover ends exactly on the static block's centre
    assert np.all(np.isfinite(out))
    names = feature_names()
    assert out[-1, names.index("cardir=eq")] == 1 and out[-1, names.index("rel.dist")] == 0
    assert extract(poses[:1], 0).shape == (1, len(names))


def test_bad_inputs():
    poses = random_walks(1, 5)[0]
    with pytest.raises(InputError, match="NaN"):
        extract(np.where(np.arange(5)[:, None, None] == 2, np.nan, poses), 0)
    with pytest.raises(InputError, match="shape"):
        extract(poses[..., :2], 0)
    with pytest.raises(InputError, match="moving"):
        extract(poses, 2)
    with pytest.raises(InputError, match="feature set"):
        extract(poses, 0, feature_set="fancy")
    with pytest.raises(InputError, match="prev"):
        extract(poses, 0, prev=np.zeros((3, 2, 3)))
    with pytest.raises(InputError, match="moving"):
        extract(np.stack([poses, poses]), np.array([0, 1, 1]))
    with pytest.raises(InputError, match="qual, quant, both"):
        feature_names("everything")


def test_documented_layout_names_every_column():
    assert tuple(c.name for c in quantitative.COLUMNS) == quantitative.NAMES
    doc = quantitative.__doc__
    for c in quantitative.COLUMNS:
        assert c.unit and c.range and c.doc
        assert c.name.split(".")[-1] in doc


def test_batch_larger_than_a_chunk_equals_loop_and_continuation():
    from lfo.features.encode import _CHUNK_FRAMES

    poses = random_walks(60, 101, seed=11)  # 6060 frames: more than one chunk, unaligned
    assert poses.shape[0] * poses.shape[1] > _CHUNK_FRAMES
    moving = np.arange(60) % 2
    batch = extract(poses, moving)
    loop = np.stack([extract(p, int(m)) for p, m in zip(poses, moving)])
    np.testing.assert_array_equal(batch, loop)
    np.testing.assert_array_equal(batch[:, 41:], extract(poses[:, 41:], moving, prev=poses[:, 40]))


def test_extract_demos_scores_captured_and_performed_alike():
    from lfo.core.demonstration import Demonstration
    from lfo.features import extract_demos

    performed = Demonstration(start=[[0.0, 0.0, 0.0], [0.4, 0.1, 0.3]], steps=[Step(1, (0.1, 0.1, 0.0))], moving=1,
                              block_size=0.15)
    captured = Demonstration(start=performed.start, frames=performed.poses(), moving=1, block_size=0.15)
    a, b = extract_demos([performed, captured], feature_set="both")
    np.testing.assert_array_equal(a, b)
    np.testing.assert_array_equal(a, extract(performed.poses(), 1, block_size=0.15))


def test_docs_table_lists_every_default_column():
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[2] / "docs" / "features.md").read_text(encoding="utf-8")
    missing = [n for n in feature_names("both") if f"`{n}`" not in doc]
    assert not missing, f"docs/features.md does not document {missing}"


@pytest.mark.parametrize("feature_set", ["qual", "qual_rel", "qual_inv"])
def test_distinct_rows_of_every_distinct_set_over_more_than_a_chunk(feature_set):
    """Each distinct set, thresholds of its own, 6060 frames (two chunks): rows[index] == extract."""
    from lfo.features.encode import _CHUNK_FRAMES

    poses = random_walks(60, 101, seed=12)
    poses[:, :, 0, 2] = np.linspace(0, 1.2, 101)  # turning movers: the relations' yaw columns vary
    assert poses.shape[0] * poses.shape[1] > _CHUNK_FRAMES
    moving = np.arange(60) % 2
    params = QSRParams(argd={"touching": 1.1, "close": 2.0, "far": 5.0, "gone": 9.0}, touch=0.3, mos=0.004,
                       orient={"square": 10.0, "mid": 30.0, "off": 45.0})
    dense = extract(poses, moving, block_size=0.05, feature_set=feature_set, params=params)
    rows, index = extract_distinct(poses, moving, block_size=0.05, params=params, feature_set=feature_set)
    np.testing.assert_array_equal(rows[index], dense)
    assert index.dtype == np.int64 and rows.shape[1] == dense.shape[-1]
    assert rows.shape[1] == len(feature_names(feature_set, params)) != len(feature_names(feature_set))


def test_several_sets_of_one_batch_are_each_sets_distinct_rows():
    """extract_distinct_sets shares the frames and the motion symbols between the sets (over two chunks,
    continued from a prefix); each set's rows and index are exactly what extract_distinct gives it alone."""
    from lfo.features.encode import extract_distinct_sets

    poses = random_walks(60, 101, seed=13)
    poses[:, :, 0, 2] = np.linspace(0, 1.2, 101)
    moving = np.arange(60) % 2
    params = QSRParams(mos=0.004)
    sets = list(DISTINCT_SETS)
    kwargs = {"block_size": 0.05, "params": params, "prev": poses[:, 0], "start": poses[:, 0] * 0.9}
    together = extract_distinct_sets(poses[:, 1:], moving, sets, **kwargs)
    for fs, (rows, index) in zip(sets, together):
        alone_rows, alone_index = extract_distinct(poses[:, 1:], moving, feature_set=fs, **kwargs)
        np.testing.assert_array_equal(rows, alone_rows)
        np.testing.assert_array_equal(index, alone_index)
    with pytest.raises(InputError, match="'both' has continuous columns"):
        extract_distinct_sets(poses, moving, ["qual", "both"])


def test_distinct_rows_refuse_the_sets_with_continuous_columns():
    for feature_set in ("quant", "both"):
        with pytest.raises(InputError) as err:
            extract_distinct(np.zeros((3, 2, 3)), 0, feature_set=feature_set)
        assert err.value.message == (f"extract_distinct: feature set {feature_set!r} has continuous columns; "
                                     f"expected one of {', '.join(DISTINCT_SETS)}")
    assert set(DISTINCT_SETS) == set(FEATURE_SETS) - {"quant", "both"}


def test_extract_demos_passes_the_set_the_thresholds_and_the_speed():
    from lfo.core.demonstration import Demonstration
    from lfo.features import extract_demos

    demo = Demonstration(start=[[0.0, 0.0, 0.0], [0.4, 0.1, 0.3]], steps=[Step(1, (0.1, 0.1, 0.0))], moving=1,
                         block_size=0.15)
    params = QSRParams(argd={"close": 2.0, "far": 4.0})
    (default,) = extract_demos([demo])
    assert default.shape[-1] == len(feature_names("both"))
    (qual,) = extract_demos([demo], feature_set="qual", params=params, speed=0.05)
    np.testing.assert_array_equal(qual, extract(demo.poses(0.05), 1, 0.15, "qual", params))
    assert len(qual) != len(extract(demo.poses(), 1, 0.15, "qual"))  # the speed sets the frame count


@pytest.mark.parametrize("args, message", [
    ((object(), 0), None),
    ((np.zeros((4, 3, 3)), 0), "poses: expected shape (T, 2, 3) or (N, T, 2, 3), got (4, 3, 3)"),
    ((np.full((2, 2, 3), np.inf), 0), "poses: contains NaN or infinite values"),
    ((np.zeros((2, 2, 3)), 2), "moving: expected 0 or 1 (per sequence), got 2"),
    ((np.zeros((2, 2, 3)), 0.5), "moving: expected 0 or 1 (per sequence), got 0.5"),
])
def test_bad_poses_and_movers_are_refused_with_the_reason(args, message):
    with pytest.raises(InputError) as err:
        extract(*args)
    assert err.value.message == (message or "poses: expected numbers of shape (T, 2, 3) or (N, T, 2, 3)")


def test_bad_previous_frames_and_block_sizes_are_refused_with_the_reason():
    poses = np.zeros((3, 2, 3))
    poses[:, 1, 0] = 0.5
    for prev, message in [(np.full((2, 3), np.nan), "prev: contains NaN or infinite values"),
                          (np.zeros((3, 3)), "prev: expected shape (2, 3) (the frame before poses[..., 0, :, :]), got (3, 3)")]:
        with pytest.raises(InputError) as err:
            extract(poses, 0, prev=prev)
        assert err.value.message == message
    for size in (0.0, -0.15, math.inf):
        with pytest.raises(InputError) as err:
            extract(poses, 0, block_size=size)
        assert err.value.message == f"block_size: expected a positive size in metres, got {size!r}"
    assert extract(poses, 0, block_size=1e-3).shape == (3, len(feature_names("both")))


def test_group_sizes_add_up_to_the_named_columns():
    from lfo.features.encode import group_sizes, qualitative_names

    params = QSRParams(argd={"a": 1.0, "b": 2.0, "c": 4.0, "d": 8.0})
    assert sum(group_sizes()) == len(qualitative_names()) == len(feature_names("qual"))
    assert sum(group_sizes(params, relations=True)) == len(feature_names("qual_rel", params))
    assert sum(group_sizes(params, relations=True, compass=False)) == len(feature_names("qual_inv", params))


def test_the_contact_column_follows_the_touch_threshold():
    poses = np.zeros((1, 2, 3))
    poses[0, 1, 0] = 0.125 + 0.01  # 1 cm gap: touching within 0.1 sizes of a 0.125 m block, not within 0.05
    names = feature_names("qual_rel")
    ec = names.index("rcc=ec")
    assert extract(poses, 0, block_size=0.125, feature_set="qual_rel")[0, ec] == 1.0
    tight = QSRParams(touch=0.05)
    assert extract(poses, 0, block_size=0.125, feature_set="qual_rel", params=tight)[0, ec] == 0.0
    rows, index = extract_distinct(poses, 0, block_size=0.125, params=tight, feature_set="qual_rel")
    assert rows[index][0, ec] == 0.0
