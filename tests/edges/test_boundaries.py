"""Exactly at each threshold the code compares against, and on either side of it (issue 24's survivors).

Each expectation comes from the documented rule (QSRLib's strict comparisons, the evaluator's
table in docs), worked out by hand for layouts placed on the boundary, not from the code under test.
"""

from __future__ import annotations

import os
import stat

import numpy as np
import pytest

from lfo.core.demonstration import Demonstration
from lfo.evaluate.rules import grade, measure
from lfo.features.qsr import moving_code, qtc_symbols
from lfo.models.datasets import span_frames
from lfo.review.validation import parse_grade
from lfo.utils import atomic
from lfo.utils.errors import InputError

EPS = 1e-9


@pytest.mark.parametrize("step, code", [(0.005 - EPS, 0), (0.005, 0), (0.005 + EPS, 1)])
def test_mos_is_moving_only_beyond_the_threshold(step, code):
    """QSRLib mos: moving when the displacement is strictly greater than the threshold (code 1 = m)."""
    xy = np.array([[0.0, 0.0], [step, 0.0]])
    assert moving_code(xy, 0.005)[1] == code


@pytest.mark.parametrize("shift, symbol", [(0.01 - EPS, 0), (0.01, 0), (0.01 + EPS, -1), (-0.01, 0), (-0.01 - EPS, 1)])
def test_qtc_distance_symbol_needs_more_than_the_quantum(shift, symbol):
    """A moves along the A->B line by ``shift`` (towards B positive): '-' (code -1) only beyond the quantum."""
    a0, b0 = np.array([[0.0, 0.0]]), np.array([[1.0, 0.0]])
    q = qtc_symbols(a0, b0, a0 + [shift, 0.0], b0, 0.01)[:, 0]
    assert q[0] == symbol and q[1] == 0 and q[2] == 0


@pytest.mark.parametrize("lateral, symbol", [(0.01, 0), (0.01 + EPS, -1), (-0.01 - EPS, 1)])
def test_qtc_side_symbol_needs_more_than_the_quantum(lateral, symbol):
    a0, b0 = np.array([[0.0, 0.0]]), np.array([[1.0, 0.0]])
    assert qtc_symbols(a0, b0, a0 + [0.0, lateral], b0, 0.01)[2, 0] == symbol


BS = 0.125  # a power of two: block sizes convert to metres and back exactly


def _straight(d0: float, d1: float, n: int = 30, bs: float = BS) -> np.ndarray:
    """Mover on the x axis from d0 to d1 block sizes off a static cube at the origin, both yaw 0."""
    poses = np.zeros((n, 2, 3))
    poses[:, 0, 0] = np.linspace(d0, d1, n) * bs
    return poses


@pytest.mark.parametrize("ratio, expected", [(0.7 - 1e-6, 1.0), (0.7, 1.0), (0.7 + 1e-6, 0.5), (0.9, 0.5),
                                             (0.9 + 1e-6, 0.0)])
def test_closer_grade_at_its_thresholds(ratio, expected):
    """closer: 1 when d1 <= 0.7 d0 (no overlap), 0.5 when d1 <= 0.9 d0, else 0."""
    q = measure(_straight(4.0, 4.0 * ratio), 0, BS)
    assert grade(q, "closer") == expected


@pytest.mark.parametrize("ratio, expected", [(1 / 0.7 + 1e-6, 1.0), (1 / 0.7 - 1e-6, 0.5), (1 / 0.9 - 1e-6, 0.0)])
def test_away_grade_at_its_thresholds(ratio, expected):
    q = measure(_straight(2.0, 2.0 * ratio), 0, BS)
    assert grade(q, "away") == expected


@pytest.mark.parametrize("d1, yaw_deg, expected", [(1.3, 20.0, 1.0), (1.3 + 1e-6, 0.0, 0.5), (1.2, 20.0 + 1e-4, 0.5),
                                                  (1.2, 89.0, 1.0), (1.2, 91.0, 1.0), (1.2, 45.0, 0.5)])
def test_next_to_grade_at_adjacent_and_aligned(d1, yaw_deg, expected):
    """next to: 1 when it ends within 1.3 block sizes, centre to centre, aligned within 20 degrees
    modulo 90 (89 and 91 degrees are 1 and 1 off square); else 0.5 while the gap is under one block."""
    poses = _straight(5.0, d1)
    poses[-1, 0, 2] = np.radians(yaw_deg)
    assert grade(measure(poses, 0, BS), "next_to") == expected


def test_the_graded_span_keeps_its_first_and_last_frame():
    """The rule reads the annotated span inclusive of both ends: a take that reaches B only in the
    span's last frame is closer; cut one frame short it would not be."""
    poses = _straight(4.0, 4.0, n=20)
    poses[15, 0, 0] = 2.0 * BS  # the span's last frame, the only one where A is near
    d = Demonstration(start=poses[0].copy(), action="closer", moving=0, frames=poses, block_size=BS,
                      source={"span": [105, 115], "frame0": 100})
    assert span_frames(d) == (5, 15)
    from lfo.evaluate.rules import evaluate

    assert evaluate(d, "closer") == 1.0


@pytest.mark.parametrize("value", [0, 10, "0", " 10 "])
def test_grade_limits_are_accepted(value):
    assert parse_grade(value) in (0, 10)


@pytest.mark.parametrize("value", [-1, 11, "11", "-1", 10.5, True])
def test_grades_past_the_limits_are_refused(value):
    with pytest.raises(InputError):
        parse_grade(value)


def test_atomic_write_arrives_whole_leaves_no_temporary_and_follows_the_umask(tmp_path):
    old = os.umask(0o027)
    try:
        atomic.write_text(tmp_path / "a.txt", "hello")
    finally:
        os.umask(old)
    assert (tmp_path / "a.txt").read_text() == "hello"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]
    assert stat.S_IMODE((tmp_path / "a.txt").stat().st_mode) == 0o640
    old = os.umask(0o022)
    try:
        atomic.write_json(tmp_path / "b.json", {"k": 1})
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "b.json").stat().st_mode) == 0o644
