"""The demonstration type: JSON round trip, validation, step interpolation."""

import json
import math

import numpy as np
import pytest

from lfo.core.angles import wrap_quarter
from lfo.core.demonstration import Demonstration, Step, interpolate_steps, load_trajectories, save_trajectories
from lfo.utils.errors import InputError

EXAMPLE = {
    "format": "lfo.trajectory/1", "action": "around", "sentence": "Slide A around B",
    "block_size": 0.15, "table": [-0.76, -0.76, 0.76, 0.76], "moving": 0,
    "start": [[0.10, -0.20, 0.3], [-0.25, 0.05, 1.1]],
    "steps": [{"object": 0, "to": [0.05, 0.22, 0.4], "ok": True, "progress": 0.31}],
    "planner": "greedy-continuous", "sim": "2d", "seconds": 0.08,
}


def test_format_example_round_trips(tmp_path):
    path = tmp_path / "t.json"
    path.write_text(json.dumps([EXAMPLE]))
    (demo,) = load_trajectories(path)
    assert demo.action == "around" and demo.moving == 0 and demo.steps[0].progress == 0.31
    save_trajectories(tmp_path / "u.json", [demo])
    again = json.loads((tmp_path / "u.json").read_text())[0]
    for key, value in EXAMPLE.items():
        assert again[key] == value, key


def test_unknown_keys_are_kept_and_alias_actions_accepted(tmp_path):
    obj = dict(EXAMPLE, action="toward", rating={"grade": 7})
    demo = Demonstration.from_json(obj)
    assert demo.action == "closer"
    assert demo.to_json()["rating"] == {"grade": 7}


def test_interpolation_reaches_targets_and_skips_refused_steps():
    start = np.array([[0.0, 0.0, 0.0], [0.5, 0.5, 0.0]])
    steps = [Step(0, (0.3, 0.0, 0.7)), Step(0, (9.0, 9.0, 0.0), ok=False), Step(0, (0.3, 0.3, 0.0))]
    frames = interpolate_steps(start, steps, fps=30, speed=0.3)
    assert frames.shape[1:] == (2, 3)
    np.testing.assert_allclose(frames[0], start)
    np.testing.assert_allclose(frames[-1, 0], [0.3, 0.3, 0.0])
    np.testing.assert_allclose(frames[:, 1], np.repeat(start[1:2], len(frames), axis=0))
    speeds = np.hypot(*np.diff(frames[:, 0, :2], axis=0).T) * 30
    assert speeds.max() <= 0.3 + 1e-9
    # 0.7 rad is 0.7 - pi/2 = -0.87 rad away mod pi/2: the yaw turns the short way (|d| <= pi/4).
    assert np.all(np.abs(np.diff(frames[:, 0, 2])) <= math.pi / 4 / 30 * 30)


def test_step_frame_ends_match_interpolation():
    demo = Demonstration.from_json(dict(EXAMPLE, steps=[
        {"object": 0, "to": [0.3, 0.0, 0.0]}, {"object": 0, "to": [5, 5, 0], "ok": False}, {"object": 0, "to": [0.3, 0.4, 0.0]}]))
    ends = demo.step_frame_ends()
    assert ends[0] == ends[1] < ends[2] == len(demo.poses()) - 1


def test_wrap_quarter_is_periodic():
    x = np.linspace(-10, 10, 101)
    w = wrap_quarter(x)
    assert np.all((w >= -math.pi / 4) & (w < math.pi / 4))
    np.testing.assert_allclose(np.cos(4 * w), np.cos(4 * x), atol=1e-9)


@pytest.mark.parametrize("text, problem", [
    ("[{\"start\": [[0, 0, 0]]}]", "expected shape"),
    ("[{\"start\": [[0, 0, NaN], [1, 1, 0]]}]", "NaN"),
    ("[{\"start\": [[0, 0, 0], [1, 1, 0]], \"action\": \"jump\"}]", "unknown action"),
    ("[{\"start\": [[0, 0, 0], [1, 1, 0]], \"frames\": []}]", "empty"),
    ("[{\"start\": [[0, 0, 0], [1, 1, 0]], \"format\": \"other/2\"}]", "format"),
    ("{not json", "malformed JSON"),
])
def test_bad_trajectories_name_the_file(tmp_path, text, problem):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(InputError) as err:
        load_trajectories(path)
    assert str(path) in str(err.value) and problem in str(err.value)


def test_missing_file():
    with pytest.raises(InputError, match="no such file"):
        load_trajectories("/nonexistent/trajectories.json")
