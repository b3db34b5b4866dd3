"""The issue's figures on the six real sessions (skipped where ../shared/data is absent).

Measured (docs/capture.md): 110 demonstrations, 5 actions, every pose inside the fitted table;
static block inside the annotated span: position std < 1 cm for 97.3 %, yaw std < 2 deg for
95.5 %; over the whole cut (span + margins) both at once for 90.0 %, and for 95.2 % of the 104
cuts in which the performer did not really move the object block (net move > 4 cm in 6 of 110);
subject = the block that moves most in 108 of 110.
"""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest

from lfo.capture.demos import load_captures, object_displacement, span_frames, static_jitter
from lfo.core.actions import ACTIONS

pytestmark = pytest.mark.shared_data


@pytest.fixture(scope="module")
def captures(shared_data):
    return load_captures(shared_data / "ecat")


def test_counts_and_actions(captures):
    demos = captures.demos
    assert len(demos) == 110
    assert Counter(d.action for d in demos) == {"closer": 30, "past": 22, "next_to": 20, "around": 19, "away": 19}
    assert set(d.action for d in demos) == set(ACTIONS)
    assert sum(r.skipped for r in captures.reports) == 0


def test_demonstration_contract(captures):
    for d in captures.demos:
        assert {"session", "annotation", "span", "frame0"} <= set(d.source)
        s0, s1 = d.source["span"]
        assert d.source["frame0"] == max(0, s0 - 15)
        trailing = len(d.frames) - (s0 - d.source["frame0"]) - (s1 - s0 + 1)
        assert 0 <= trailing <= 15  # the margin after the span (shorter only at the session's end)
        assert d.frames.shape[1:] == (2, 3) and np.isfinite(d.frames).all()
        assert d.names[d.moving] in d.sentence and d.sentence.endswith(d.names[1 - d.moving])
        assert np.all(np.abs(d.frames[:, :, 2]) <= np.pi / 4 + 1e-9)


def test_every_pose_inside_the_fitted_table(captures):
    extents = Counter(tuple(round(v, 3) for v in d.table) for d in captures.demos)
    # the 5 ft table; one session's data span more than it along x and grow it by 2 cm each side
    assert extents == {(-0.762, -0.762, 0.762, 0.762): 91, (-0.782, -0.762, 0.782, 0.762): 19}
    for d in captures.demos:
        xmin, ymin, xmax, ymax = d.table
        x, y = d.frames[..., 0], d.frames[..., 1]
        assert (x >= xmin).all() and (x <= xmax).all() and (y >= ymin).all() and (y <= ymax).all()


def test_static_block_jitter_inside_the_span(captures):
    stats = np.array([static_jitter(span_frames(d), d.static) for d in captures.demos])
    assert np.mean(stats[:, 0] < 0.01) >= 0.95
    assert np.mean(stats[:, 1] < 2.0) >= 0.95


def test_static_block_jitter_over_the_whole_cut(captures):
    demos = captures.demos
    stats = np.array([static_jitter(d.frames, d.static) for d in demos])
    ok = (stats[:, 0] < 0.01) & (stats[:, 1] < 2.0)
    moved = np.array([object_displacement(d.frames, d.static) > 0.04 for d in demos])
    assert moved.sum() <= 0.1 * len(demos)  # performers moved the object block in a few cuts
    assert ok[~moved].mean() >= 0.95
    assert ok.mean() >= 0.88  # regression guard on the strict figure (measured 0.90)


def test_subject_is_the_salient_block(captures):
    disagreements = sum(r.salience_disagreements for r in captures.reports)
    assert disagreements == 2  # of 110: the subject moves more than the object in 108


#: What the capture path did to each real session (counted once on 2026-12-20; a change here is a
#: change of behaviour to explain): faces dropped (non-finite), rejected, frames filled, gaps rerouted,
#: filled frames cleared off the other cube, margin frames held, takes mostly filled, salience
#: disagreements, demonstrations, frames.
KNOWN_REPORTS = {
    "SlideAround/Session1": (42, 695, 1615, 5, 135, 0, 9, 0, 19, 2439),
    "SlideAway/Session1": (45, 189, 1479, 0, 0, 27, 7, 0, 19, 1372),
    "SlideNext/Session1": (180, 947, 1705, 0, 173, 15, 6, 1, 20, 1775),
    "SlidePast/Session1": (98, 846, 1179, 0, 7, 2, 11, 1, 22, 1769),
    "SlideToward/Session1": (313, 792, 835, 0, 21, 0, 4, 0, 10, 781),
    "SlideToward/Session3": (110, 720, 1875, 0, 0, 57, 9, 0, 20, 1561),
}


def test_reports_count_what_was_done(captures):
    got = {r.session: (r.faces_dropped, r.faces_rejected, r.frames_filled, r.gaps_rerouted, r.frames_cleared,
                       r.frames_held, r.mostly_filled, r.salience_disagreements, r.demonstrations, r.frames)
           for r in captures.reports}
    assert got == KNOWN_REPORTS
    for r in captures.reports:
        assert r.frames == sum(len(d.frames) for d in captures.demos if d.source["session"] == r.session)
        assert r.flicker_rejected == 0 and r.skipped == 0


def test_circles_hidden_behind_the_object_block_are_refilled_the_long_way(captures, shared_data):
    """The mover of "around" vanishes behind the other cube; joined the short way, 5 of 19
    circles became arcs of 39-125 degrees. Rerouted, every one sweeps at least 180 degrees, and
    no other session is touched."""
    from lfo.evaluate.rules import measure

    def sweeps(result):
        return [abs(measure(span_frames(d), d.moving, d.block_size)["sweep_deg"])
                for d in result.demos if d.action == "around"]

    rerouted = {r.session: r.gaps_rerouted for r in captures.reports}
    assert rerouted.pop("SlideAround/Session1") >= 3 and not any(rerouted.values())
    assert min(sweeps(captures)) >= 180
    plain = load_captures(shared_data / "ecat" / "SlideAround", reroute=False)
    assert sum(s < 130 for s in sweeps(plain)) == 5
