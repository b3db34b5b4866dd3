"""Performer styles: each parameter moves what it says, and the shared performer is untouched."""

from __future__ import annotations

import numpy as np
import pytest

from lfo.synth.performer import SHARED, STYLES, Style, perform_session

B = 0.1524


def _takes(action, style, n=12, seed=3):
    s = perform_session(action, n, np.random.default_rng(seed), style=style)
    out = []
    for p in s.performances:
        seg = s.poses[p.onset: p.release_end + 1]
        rel = seg[:, p.moving, :2] - seg[0, 1 - p.moving, :2]
        out.append({"d0": np.hypot(*rel[0]) / B, "d1": np.hypot(*rel[-1]) / B, "frames": p.stop - p.onset,
                    "hand": int(s.hand[:, p.moving].sum()), "seg": seg, "p": p})
    return s, out


def test_the_shared_style_is_the_default_draw_for_draw():
    a = perform_session("past", 5, np.random.default_rng(1))
    b = perform_session("past", 5, np.random.default_rng(1), style=Style())
    np.testing.assert_array_equal(a.poses, b.poses)
    assert SHARED == Style()


def test_reach_and_start_scale_distances():
    _, shared = _takes("away", SHARED)
    _, short = _takes("away", STYLES["short"])
    gain = lambda takes: np.median([t["d1"] - t["d0"] for t in takes])  # noqa: E731
    assert gain(short) < 0.75 * gain(shared)
    assert np.median([t["d0"] for t in short]) < np.median([t["d0"] for t in shared])
    _, long_ = _takes("closer", STYLES["long"])
    assert all(t["d1"] <= 0.7 * t["d0"] for t in long_)  # still a "closer": it only stops further off


def test_speed_changes_how_long_a_slide_takes():
    _, fast = _takes("closer", STYLES["fast"])
    _, slow = _takes("closer", STYLES["hesitant"])
    per_block = lambda takes: np.median([t["frames"] / max(t["d0"] - t["d1"], 0.5) for t in takes])  # noqa: E731
    assert per_block(fast) * 2 < per_block(slow)


def test_side_fixes_the_sense_of_around():
    s, _ = _takes("around", STYLES["curvy"], n=10)
    ccw = [not p.clockwise for p in s.performances]
    assert sum(ccw) >= 7  # side 0.85: mostly counter-clockwise
    s2, _ = _takes("around", Style(side=0.0), n=10)
    assert all(p.clockwise for p in s2.performances)


def test_overshoot_goes_past_the_end_and_comes_back():
    _, takes = _takes("away", Style(overshoot=1.0), n=6)
    beyond = []
    for t in takes:
        seg, m = t["seg"], t["p"].moving
        d = np.hypot(*(seg[:, m, :2] - seg[0, 1 - m, :2]) .T)
        beyond.append(d.max() > d[-1] + 0.05 * B)  # further out than where it ends
    assert sum(beyond) >= 4  # an overshoot that would leave the table is not made


def test_hide_keeps_the_hand_on_the_cube_longer():
    _, shared = _takes("closer", SHARED, n=6, seed=4)
    _, hidden = _takes("closer", Style(hide=3.0), n=6, seed=4)
    assert sum(t["hand"] for t in hidden) > sum(t["hand"] for t in shared) + 6 * 20


@pytest.mark.parametrize("name", sorted(STYLES))
def test_every_style_generates_and_keeps_cubes_apart(name):
    from lfo.core.footprints import overlap

    s = perform_session("next_to", 6, np.random.default_rng(0), style=STYLES[name])
    free = ~s.lifted.any(1)
    assert not overlap(s.poses[free, 0], s.poses[free, 1], B, tol=-0.002).any()
