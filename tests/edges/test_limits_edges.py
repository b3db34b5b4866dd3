"""The input bounds of docs/limits.md at their edges: the bound itself accepted, one step past refused."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo.core import limits
from lfo.core.demonstration import Demonstration, Step, take_frames
from lfo.utils.errors import InputError

up, down = (lambda x: float(np.nextafter(x, math.inf))), (lambda x: float(np.nextafter(x, -math.inf)))
START = [[0.0, 0.0, 0.0], [0.5, 0.0, 0.0]]


def traj(**kw) -> dict:
    return {"format": "lfo.trajectory/1", "start": START} | kw


@pytest.mark.parametrize("key, lo, hi", [("fps", 1e-3, limits.MAX_FPS),
                                          ("speed", limits.MIN_SPEED, limits.MAX_SPEED),
                                          ("block_size", limits.MIN_BLOCK_SIZE, limits.MAX_BLOCK_SIZE)])
def test_trajectory_numbers_at_their_bounds(key, lo, hi):
    for ok in (lo, hi):
        assert getattr(Demonstration.from_json(traj(**{key: ok})), key) == ok
    for bad in (down(lo), up(hi)):
        with pytest.raises(InputError, match=rf"^trajectory\.{key}: .* is outside \[.*\] \(docs/limits\.md\)$"):
            Demonstration.from_json(traj(**{key: bad}))


def test_moving_is_zero_or_one_exactly():
    assert Demonstration.from_json(traj(moving=1)).moving == 1
    for bad, message in [(2, "is outside"), (-1, "is outside"), (0.5, "expected an integer"), (True, "expected an integer")]:
        with pytest.raises(InputError, match=message):
            Demonstration.from_json(traj(moving=bad))


def test_captured_frames_up_to_the_take_maximum():
    frame = [START]
    assert len(Demonstration.from_json(traj(frames=frame * limits.MAX_TAKE_FRAMES)).frames) == limits.MAX_TAKE_FRAMES
    with pytest.raises(InputError, match=rf"^trajectory\.frames: {limits.MAX_TAKE_FRAMES + 1} frames is over"):
        Demonstration.from_json(traj(frames=frame * (limits.MAX_TAKE_FRAMES + 1)))


def test_steps_up_to_their_maximum():
    steps = [{"object": 0, "to": [0.0, 0.0, 0.0], "ok": False}]  # refused steps add no frames
    assert len(Demonstration.from_json(traj(steps=steps * limits.MAX_STEPS)).steps) == limits.MAX_STEPS
    with pytest.raises(InputError, match=rf"^trajectory\.steps: expected a list of at most {limits.MAX_STEPS} steps$"):
        Demonstration.from_json(traj(steps=steps * (limits.MAX_STEPS + 1)))


def test_interpolated_frames_counted_to_the_frame():
    """A slide of d metres at v m/s and f fps adds ceil(d / v * f) frames, plus the start frame."""
    n = limits.MAX_TAKE_FRAMES - 1  # frames the slide may add
    step = Step(0, (n / 1000, 0.0, 0.0))  # n mm at 1 m/s and 1000 fps: exactly n frames
    assert take_frames(np.zeros((2, 3)), [step], fps=1000.0, speed=1.0) == limits.MAX_TAKE_FRAMES
    longer = Step(0, ((n + 1) / 1000, 0.0, 0.0))
    with pytest.raises(InputError, match=rf"make over {limits.MAX_TAKE_FRAMES} frames"):
        take_frames(np.zeros((2, 3)), [longer], fps=1000.0, speed=1.0)


def test_coordinates_up_to_the_maximum():
    edge = limits.MAX_COORD
    assert Demonstration.from_json(traj(start=[[edge, -edge, 0.0], [0.0, 0.0, 0.0]], table=[-edge, -edge, edge, edge]))
    with pytest.raises(InputError, match=r"^trajectory\.start: a coordinate beyond 100 m"):
        Demonstration.from_json(traj(start=[[up(edge), 0.0, 0.0], [0.0, 0.0, 0.0]]))
    with pytest.raises(InputError, match=r"^table: .* is outside \[-100, 100\]"):
        limits.table_extent([-up(edge), 0, 1, 1])


def test_number_accepts_exactly_the_closed_interval():
    assert limits.number(0, "x", 0, 1) == 0.0 and limits.number(1, "x", 0, 1) == 1.0
    assert type(limits.number(3, "n", 0, 5, integer=True)) is int
    assert limits.number(3.0, "n", 0, 5, integer=True) == 3
    for bad, message in [(up(1.0), "x: 1.0000000000000002 is outside [0, 1] (docs/limits.md)"),
                         (-0.5, "x: -0.5 is outside [0, 1] (docs/limits.md)"),
                         (math.nan, "x: nan is outside [0, 1] (docs/limits.md)"),
                         ("1", "x: expected a number, got '1'"), (None, "x: expected a number, got 'None'")]:
        with pytest.raises(InputError) as err:
            limits.number(bad, "x", 0, 1)
        assert err.value.message == message


def test_table_extent_needs_min_below_max():
    assert limits.table_extent([-1, -1, 1, 1]) == (-1.0, -1.0, 1.0, 1.0)
    for bad in ([0, 0, 0, 1], [0, 1, 1, 1], [0, 0, 1], "square"):
        with pytest.raises(InputError, match=r"^table: expected \[xmin, ymin, xmax, ymax\]"):
            limits.table_extent(bad)


def test_json_files_up_to_the_size_limit(tmp_path):
    path = tmp_path / "t.json"
    path.write_bytes(b" " * 1024)
    limits.file_size(path, limit=1024)
    path.write_bytes(b" " * 1025)
    with pytest.raises(InputError, match="over the 0 MiB limit"):
        limits.file_size(path, limit=1024)
