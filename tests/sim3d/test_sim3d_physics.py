"""The hand slides a cube along a straight path with friction and contact."""

from __future__ import annotations

import math

import numpy as np
import pytest

from lfo.core.angles import wrap_quarter
from lfo.core.demonstration import Step
from lfo.sim3d.physics import execute_plan
from lfo.sim3d.scene import Scene


@pytest.fixture(scope="module")
def scene() -> Scene:
    return Scene.build()


def test_slide_reaches_target(scene):
    steps = [Step(0, (0.1, 0.35, 0.5)), Step(0, (-0.4, 0.3, -0.2))]
    reached = execute_plan(scene, [[0.3, -0.2, 0.3], [-0.1, -0.3, 0.0]], steps)
    for step, poses in zip(steps, reached):
        err = np.hypot(*(poses[0, :2] - step.to[:2]))
        assert err < 0.003, f"moving cube {err * 1000:.1f} mm from its target"
        assert abs(math.degrees(wrap_quarter(poses[0, 2] - step.to[2]))) < 1.0
        assert np.allclose(poses[1], [-0.1, -0.3, 0.0], atol=1e-3), "the other cube should not move"
    assert scene.block_height(0) == pytest.approx(0.0762, abs=0.002), "the cube slides on the table, not lifted"
    assert not scene.warnings()


def test_hit_cube_is_pushed_by_physics(scene):
    # B sits on A's straight path: physics pushes it out of the way.
    start = np.array([[-0.4, 0.0, 0.0], [0.0, 0.0, 0.0]])
    reached = execute_plan(scene, start, [Step(0, (0.3, 0.0, 0.0))], park=False)[-1]
    assert reached[1, 0] > 0.1, f"B should have been pushed along +x, is at {reached[1]}"
    assert reached[0, 0] < 0.3 + 1e-3


def test_refused_steps_skipped_and_frames_recorded(scene):
    frames = []
    reached = execute_plan(scene, [[0.3, -0.2, 0.0], [-0.3, 0.2, 0.0]],
                           [Step(0, (0.0, 0.0, 0.0), ok=False), Step(0, (0.3, 0.1, 0.0))],
                           on_frame=lambda sc: frames.append(sc.block_poses()))
    assert np.allclose(reached[0][0], [0.3, -0.2, 0.0], atol=1e-3)
    # 30 fps of simulated time: frames == sim time * 30 (+1 for the first).
    assert len(frames) == pytest.approx(scene.data.time * 30 + 1, abs=1.5)
    moving = np.array([f[0] for f in frames])
    assert np.ptp(moving[:, 1]) == pytest.approx(0.3, abs=0.01)


def test_seeded_runs_identical():
    runs = []
    for _ in range(2):
        sc = Scene.build()
        runs.append(execute_plan(sc, [[0.3, -0.2, 0.1], [0.0, 0.1, 0.0]], [Step(0, (-0.3, 0.1, 0.3))])[-1])
    assert np.array_equal(runs[0], runs[1])
