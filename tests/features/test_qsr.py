"""QSR relations on hand-built traces, and agreement with a scalar restatement of QSRLib."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from lfo.core.constants import BLOCK_SIZE
from lfo.features import qsr
from lfo.features.qsr import QSRParams, relations
from lfo.utils.errors import InputError
from tests.helpers import qsrlib_reference as ref

BS = BLOCK_SIZE
SPEED = 0.01  # m/frame, a brisk slide (0.3 m/s at 30 fps)


def collapse(seq):
    """Adjacent duplicates removed: the order of distinct labels a trace visits."""
    return [k for k, _ in itertools.groupby(seq)]


def trace(a_xy, b_xy, yaw_a=0.0, yaw_b=0.0):
    """Poses (T, 2, 3) from two (T, 2) centre paths (block 0 = A, block 1 = B)."""
    a_xy, b_xy = np.broadcast_arrays(np.asarray(a_xy, float), np.asarray(b_xy, float))
    poses = np.zeros((len(a_xy), 2, 3))
    poses[:, 0, :2], poses[:, 1, :2] = a_xy, b_xy
    poses[:, 0, 2], poses[:, 1, 2] = yaw_a, yaw_b
    return poses


def straight(p0, p1, speed=SPEED):
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    n = int(round(np.linalg.norm(p1 - p0) / speed))
    return p0 + np.linspace(0, 1, n + 1)[:, None] * (p1 - p0)


# --------------------------------------------------------------------------- hand-built traces
def test_slide_straight_toward():
    a = straight([-8 * BS, 0.0], [-1.05 * BS, 0.0])
    poses = trace(a, [0.0, 0.0])
    r = relations(poses, moving=0, block_size=BS)
    assert r["cardir"] == ["w"] * len(a)
    assert r["qtccs"][0] is None and set(r["qtccs"][1:]) == {"-,0,0,0"}
    assert collapse(r["argd"]) == ["far", "near", "close"]
    # Transitions exactly where the distance crosses 6 -> 3 -> 1.5 block sizes (d <= threshold).
    dist = np.hypot(*(a - 0.0).T)
    want = np.where(dist <= 1.5 * BS, "close", np.where(dist <= 3 * BS, "near", "far"))
    assert r["argd"] == want.tolist()
    assert r["mos"]["A"] == [None] + ["m"] * (len(a) - 1)
    assert r["mos"]["B"] == [None] + ["s"] * (len(a) - 1)


def test_slide_away_and_role_swap():
    a = straight([0.0, 1.1 * BS], [0.0, 7 * BS])  # north of B, moving north
    poses = trace([0.3, 0.1], a + [0.3, 0.1])  # block 0 = B (static), block 1 = A (the mover)
    r = relations(poses, moving=1, block_size=BS)
    assert set(r["cardir"]) == {"n"}
    assert set(r["qtccs"][1:]) == {"+,0,0,0"}
    assert collapse(r["argd"]) == ["close", "near", "far"]
    assert set(r["mos"]["A"][1:]) == {"m"} and set(r["mos"]["B"][1:]) == {"s"}


def test_slide_past_north_of_the_static_block():
    a = straight([-0.8, 0.2], [0.8, 0.2])
    r = relations(trace(a, [0.0, 0.0]), 0, BS, QSRParams(qtc=0.001))
    assert collapse(r["cardir"]) == ["w", "nw", "n", "ne", "e"]
    q = [s.split(",") for s in r["qtccs"][1:]]
    assert collapse([s[0] for s in q])[0] == "-" and collapse([s[0] for s in q])[-1] == "+"
    assert set(collapse([s[0] for s in q])) <= {"-", "0", "+"}
    assert {s[1] for s in q} == {"0"} and {s[3] for s in q} == {"0"}  # B does not move
    assert {s[2] for s in q} == {"-"}  # moving east north of B: left of the line A->B
    assert collapse(r["argd"]) == ["far", "near", "close", "near", "far"]  # nearest: 0.2 m = 1.3 BS


def test_slide_around_counter_clockwise_visits_all_directions():
    t = np.linspace(0, 2 * math.pi, 121)
    a = 0.4 * np.stack([np.cos(t), np.sin(t)], axis=1) + [0.1, -0.1]
    r = relations(trace(a, [0.1, -0.1]), 0, BS)
    assert collapse(r["cardir"]) == ["e", "ne", "n", "nw", "w", "sw", "s", "se", "e"]
    # Tangential motion: no distance change above the quantum, always to the right of A->B.
    assert set(r["qtccs"][1:]) == {"0,0,+,0"}
    assert set(r["argd"]) == {"near"}  # 0.4 m = 2.6 block sizes


def test_slide_around_clockwise_is_the_mirror():
    t = np.linspace(0, -2 * math.pi, 121)
    a = 0.4 * np.stack([np.cos(t), np.sin(t)], axis=1)
    r = relations(trace(a, [0.0, 0.0]), 0, BS)
    assert collapse(r["cardir"]) == ["e", "se", "s", "sw", "w", "nw", "n", "ne", "e"]
    assert set(r["qtccs"][1:]) == {"0,0,-,0"}


def test_both_static_with_sensor_noise():
    rng = np.random.default_rng(3)
    T = 300
    a = np.array([-0.3, 0.05]) + rng.normal(0, 0.0005, (T, 2))  # ~0.5 mm marker jitter
    b = np.array([0.2, -0.1]) + rng.normal(0, 0.0005, (T, 2))
    poses = trace(a, b)
    r = relations(poses, 0, BS)
    assert r["mos"]["A"][1:] == ["s"] * (T - 1) and r["mos"]["B"][1:] == ["s"] * (T - 1)
    assert set(r["qtccs"][1:]) == {"0,0,0,0"}
    assert set(r["cardir"]) == {"w"}  # A is well west of B; 0.5 mm noise cannot flip a sector
    # Without quantisation the same noise flickers through non-zero states.
    raw = relations(poses, 0, BS, QSRParams(qtc=0.0, mos=0.0))
    assert len(set(raw["qtccs"][1:])) > 10 and set(raw["mos"]["A"][1:]) == {"m"}


def test_static_frames_are_never_collapsed():
    a = np.concatenate([straight([-0.6, 0], [-0.4, 0]), np.full((20, 2), [-0.4, 0.0])])
    r = relations(trace(a, [0.0, 0.0]), 0, BS)
    assert len(r["qtccs"]) == len(a) == len(r["cardir"]) == len(r["argd"])
    assert r["qtccs"][-20:] == ["0,0,0,0"] * 20
    assert r["mos"]["A"][-20:] == ["s"] * 20


# --------------------------------------------------------------------------- primitives vs QSRLib
def test_cardir_matches_qsrlib_definition_including_sector_boundaries():
    rng = np.random.default_rng(0)
    b = rng.uniform(-0.7, 0.7, (4000, 2))
    a = b + rng.normal(0, 0.3, (4000, 2))
    # Points exactly on sector boundaries and on the axes.
    ang = np.radians(np.arange(0, 360, 22.5))
    a = np.concatenate([a, np.stack([np.sin(ang), np.cos(ang)], 1) * 0.3])
    b = np.concatenate([b, np.zeros((len(ang), 2))])
    got = qsr.cardir(a, b)
    want = [ref.cardir(tuple(p), tuple(q)) for p, q in zip(a, b)]
    assert got.tolist() == want
    assert set(want) == set(qsr.CARDIR_LABELS) - {"eq"}


def test_cardir_compass_and_eq():
    b = np.zeros(2)
    for label, (x, y) in {"n": (0, 1), "ne": (1, 1), "e": (1, 0), "se": (1, -1), "s": (0, -1),
                          "sw": (-1, -1), "w": (-1, 0), "nw": (-1, 1)}.items():
        assert qsr.cardir(np.array([x, y]) * 0.2, b) == label  # "A is <label> of B"
    assert qsr.cardir(b, b) == "eq" and qsr.cardir([1e-12, 0.0], b) == "eq"
    assert qsr.cardir([1e-3, 0.0], b) == "e"


def test_argd_matches_qsrlib_definition():
    th = {"far": 6.0, "close": 1.5, "near": 3.0}  # order of the mapping does not matter
    d = np.concatenate([np.linspace(0, 8, 801), [1.5, 3.0, 6.0, np.nextafter(1.5, 2)]])
    assert qsr.argd(d, th).tolist() == [ref.argd(float(x), th) for x in d]
    assert qsr.argd([1.5, 3.0, 6.0, 6.01], th).tolist() == ["close", "near", "far", "far"]


def test_mos_matches_qsrlib_definition():
    rng = np.random.default_rng(1)
    xy = np.cumsum(rng.normal(0, 0.006, (500, 2)), axis=0)
    got = qsr.mos(xy, 0.005)
    assert got[0] == ""
    assert got[1:].tolist() == [ref.mos(xy[t], xy[t - 1], 0.005) for t in range(1, len(xy))]
    assert set(got[1:]) == {"m", "s"}
    assert qsr.mos(xy, 0.005, prev=xy[0])[0] == "s"


@pytest.mark.parametrize("quantum", [0.0, 0.002, 0.01])
def test_qtc_c_matches_qsrlib_double_cross(quantum):
    rng = np.random.default_rng(2)
    T = 3000
    a = np.cumsum(rng.normal(0, 0.01, (T, 2)), axis=0)
    b = rng.uniform(-0.3, 0.3, 2) + np.cumsum(rng.normal(0, 0.005, (T, 2)), axis=0)
    got = qsr.qtc_c(a, b, quantum)
    assert got.dtype == np.int8 and got.shape == (T, 4)
    assert np.all(got[0] == 0)
    want = np.array([ref.qtcc(a[t - 1], a[t], b[t - 1], b[t], quantum) for t in range(1, T)])
    np.testing.assert_array_equal(got[1:], want)
    values = {-1, 0, 1} if quantum > 0 else {-1, 1}  # no quantisation: every move is off the cross
    assert all(set(np.unique(want[:, j]).tolist()) == values for j in range(4))
    assert qsr.qtc_strings(got[1:4]) == [ref.qtcc_string(w) for w in want[:3]]


def test_qtc_c_batched_and_with_prev():
    rng = np.random.default_rng(5)
    a = rng.normal(0, 0.3, (3, 50, 2))
    b = rng.normal(0, 0.3, (3, 50, 2))
    full = qsr.qtc_c(a, b, 0.01)
    tail = qsr.qtc_c(a[:, 20:], b[:, 20:], 0.01, prev_a=a[:, 19], prev_b=b[:, 19])
    np.testing.assert_array_equal(full[:, 20:], tail)
    np.testing.assert_array_equal(full[1], qsr.qtc_c(a[1], b[1], 0.01))


def test_qtc_coincident_previous_positions_give_zeros():
    a = np.array([[0.0, 0.0], [0.1, 0.0]])
    assert qsr.qtc_c(a, np.zeros((2, 2)), 0.0)[1].tolist() == [0, 0, 0, 0]


# --------------------------------------------------------------------------- params and errors
def test_params_defaults_overrides_and_errors():
    p = QSRParams()
    assert p.to_json() == {"argd": {"close": 1.5, "near": 3.0, "far": 6.0}, "mos": 0.005, "qtc": 0.005,
                           "orient": {"aligned": 20.0, "oblique": 35.0, "diagonal": 45.0}, "touch": 0.1}
    q = QSRParams.from_mapping({"argd": {"close": 4.0, "near": 3.0, "far": 6.0}, "qtc": "0.002"})
    assert q.argd_labels == ("near", "close", "far") and q.qtc == 0.002
    for bad in ({"argd": {"close": -1}}, {"argd": {"a": 1.0, "b": 1.0}}, {"mos": float("nan")},
                {"qtc": -0.1}, {"argd": {}}, {"mos": "fast"}, {"touch": -0.1}, {"orient": {"aligned": 20.0}}):
        with pytest.raises(InputError):
            QSRParams.from_mapping(bad)


def test_relations_rejects_bad_poses():
    with pytest.raises(InputError, match="NaN"):
        relations(np.full((3, 2, 3), np.nan), 0)
    with pytest.raises(InputError, match="shape"):
        relations(np.zeros((0, 2, 3)), 0)
    with pytest.raises(InputError, match="moving"):
        relations(np.zeros((3, 2, 3)), 2)


def test_argd_thresholds_scale_with_block_size():
    poses = trace(np.array([[0.25, 0.0]]), [0.0, 0.0])
    assert relations(poses, 0, 0.1)["argd"] == ["near"]  # 2.5 block sizes
    assert relations(poses, 0, 0.2)["argd"] == ["close"]  # 1.25 block sizes
