"""Every quantitative column against a scalar re-derivation from the documented table (docs/features.md).

The oracle below is written from the column definitions with ``math`` on one frame at a time, not
from the vectorised code; a handful of frames is also checked against hand-computed numbers.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo.features.quantitative import COLUMNS, NAMES, compute

MOS = 0.005


def quarter(a: float) -> float:
    """A yaw mod pi/2 in [-pi/4, pi/4)."""
    return (a + math.pi / 4) % (math.pi / 2) - math.pi / 4


def half_turn(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def oracle(m, s, pm, ps, has_prev: float) -> dict[str, float]:
    (mx, my, mt), (sx, sy, st) = m, s
    dx, dy = mx - sx, my - sy
    dist = math.hypot(dx, dy)
    pdist = math.hypot(pm[0] - ps[0], pm[1] - ps[1])
    ys = quarter(st)
    u = math.cos(ys) * dx + math.sin(ys) * dy
    v = -math.sin(ys) * dx + math.cos(ys) * dy
    vm, vs = math.hypot(mx - pm[0], my - pm[1]), math.hypot(sx - ps[0], sy - ps[1])
    turn = 0.0
    if dist > 0 and pdist > 0:
        turn = half_turn(math.atan2(dy, dx) - math.atan2(pm[1] - ps[1], pm[0] - ps[0]))
    rank = 0.0 if abs(vm - vs) <= MOS else math.copysign(1.0, vm - vs)
    return {
        "m.x": mx, "m.y": my, "m.sin4yaw": math.sin(4 * mt), "m.cos4yaw": math.cos(4 * mt),
        "s.x": sx, "s.y": sy, "s.sin4yaw": math.sin(4 * st), "s.cos4yaw": math.cos(4 * st),
        "rel.dx": dx, "rel.dy": dy, "rel.dist": dist,
        "rel.sin_bearing": dy / dist if dist else 0.0, "rel.cos_bearing": dx / dist if dist else 0.0,
        "rel.u": u, "rel.v": v,
        "rel.sin_bearing_s": v / dist if dist else 0.0, "rel.cos_bearing_s": u / dist if dist else 0.0,
        "rel.sin4yaw": math.sin(4 * (mt - st)), "rel.cos4yaw": math.cos(4 * (mt - st)),
        "d.m.x": mx - pm[0], "d.m.y": my - pm[1], "d.m.yaw": quarter(mt - pm[2]), "d.m.speed": vm,
        "d.s.x": sx - ps[0], "d.s.y": sy - ps[1], "d.s.yaw": quarter(st - ps[2]), "d.s.speed": vs,
        "d.rel.dist": dist - pdist, "d.rel.bearing": turn,
        "d.rel.yaw": quarter((mt - st) - (pm[2] - ps[2])),
        "sal.m": vm / (vm + vs + MOS), "sal.s": vs / (vm + vs + MOS), "sal.rank": rank, "has_prev": has_prev,
    }


def run(frames: np.ndarray, before: np.ndarray, has_prev: np.ndarray) -> np.ndarray:
    out = np.full((len(COLUMNS),) + frames.shape[:-2], np.nan, dtype=np.float32)
    compute(frames, before, has_prev, MOS, out)
    return out


def test_every_column_matches_the_scalar_oracle_on_random_frames():
    rng = np.random.default_rng(3)
    cur = np.concatenate([rng.uniform(-0.7, 0.7, (200, 2, 2)), rng.uniform(-4, 4, (200, 2, 1))], axis=2)
    before = cur + np.concatenate([rng.normal(0, 0.01, (200, 2, 2)), rng.normal(0, 0.05, (200, 2, 1))], axis=2)
    before[:20, 1] = cur[:20, 1]  # the static block standing still
    before[20:40] = cur[20:40]  # nothing moving
    has_prev = (np.arange(200) % 7 != 0).astype(float)
    out = run(cur, before, has_prev)
    for t in range(200):
        want = oracle(cur[t, 0], cur[t, 1], before[t, 0], before[t, 1], has_prev[t])
        for k, name in enumerate(NAMES):
            assert out[k, t] == pytest.approx(want[name], abs=2e-6), (t, name)


def test_hand_computed_frame():
    """M at (0.3, 0.4) from S at the origin, S turned 120 degrees (= 30 degrees mod 90)."""
    ys = 2 * math.pi / 3
    cur = np.array([[[0.3, 0.4, 0.1], [0.0, 0.0, ys]]])
    before = np.array([[[0.25, 0.4, 0.05], [0.01, 0.0, ys - 0.02]]])
    out = {n: float(v) for n, v in zip(NAMES, run(cur, before, np.ones(1))[:, 0])}
    want = {"rel.dist": 0.5, "rel.sin_bearing": 0.8, "rel.cos_bearing": 0.6,
            "rel.u": 0.459808, "rel.v": 0.196410, "rel.sin_bearing_s": 0.392820, "rel.cos_bearing_s": 0.919615,
            "s.sin4yaw": 0.866025, "s.cos4yaw": -0.5,
            "d.m.x": 0.05, "d.m.y": 0.0, "d.m.yaw": 0.05, "d.m.speed": 0.05,
            "d.s.x": -0.01, "d.s.yaw": 0.02, "d.s.speed": 0.01,
            "d.rel.dist": 0.5 - 0.466476, "d.rel.yaw": 0.03,
            "sal.m": 0.769231, "sal.s": 0.153846, "sal.rank": 1.0, "has_prev": 1.0}
    for name, value in want.items():
        assert out[name] == pytest.approx(value, abs=1e-5), name


def test_coincident_centres_have_no_bearing_and_the_static_block_outpacing_ranks_minus_one():
    cur = np.array([[[0.2, 0.2, 0.0], [0.2, 0.2, 0.0]], [[0.2, 0.2, 0.0], [0.3, 0.2, 0.0]]])
    before = np.array([[[0.1, 0.2, 0.0], [0.2, 0.2, 0.0]], [[0.2, 0.2, 0.0], [0.2, 0.2, 0.0]]])
    out = dict(zip(NAMES, run(cur, before, np.array([1.0, 0.0]))))
    for name in ("rel.sin_bearing", "rel.cos_bearing", "rel.sin_bearing_s", "rel.cos_bearing_s"):
        assert out[name][0] == 0.0
    assert out["d.rel.bearing"][0] == 0.0 and out["d.rel.bearing"][1] == 0.0  # coincident before, then apart
    assert out["sal.rank"].tolist() == [1.0, -1.0] and out["has_prev"].tolist() == [1.0, 0.0]


@pytest.mark.parametrize("gap, rank", [(MOS * 1.2, 1.0), (MOS * 0.8, 0.0), (-MOS * 1.2, -1.0), (-MOS * 0.8, 0.0)])
def test_salience_rank_needs_more_than_the_dead_band(gap, rank):
    """M moves 0.01 + gap, S 0.01: the rank is the sign only beyond the mos dead band."""
    cur = np.array([[[0.5 + 0.01 + gap, 0.0, 0.0], [-0.5 + 0.01, 0.0, 0.0]]])
    before = np.array([[[0.5, 0.0, 0.0], [-0.5, 0.0, 0.0]]])
    out = dict(zip(NAMES, run(cur, before, np.ones(1))))
    assert out["sal.rank"][0] == rank


def test_no_motion_and_no_dead_band_give_zero_salience_not_nan():
    cur = np.array([[[0.1, 0.0, 0.0], [0.3, 0.0, 0.0]]])
    out = np.full((len(COLUMNS), 1), np.nan, dtype=np.float32)
    compute(cur, cur.copy(), np.ones(1), 0.0, out)
    got = dict(zip(NAMES, out[:, 0]))
    assert got["sal.m"] == 0.0 and got["sal.s"] == 0.0 and got["sal.rank"] == 0.0


def test_salience_rank_exactly_at_the_dead_band_is_zero():
    """M steps 2/256 m, S 1/256 m: the difference is exactly mos = 1/256 (binary exact): not more, rank 0."""
    mos = 1 / 256
    cur = np.array([[[0.5 + 2 * mos, 0.0, 0.0], [-0.5 + mos, 0.0, 0.0]]])
    before = np.array([[[0.5, 0.0, 0.0], [-0.5, 0.0, 0.0]]])
    out = np.full((len(COLUMNS), 1), np.nan, dtype=np.float32)
    compute(cur, before, np.ones(1), mos, out)
    assert dict(zip(NAMES, out[:, 0]))["sal.rank"] == 0.0
