"""lfo/Slide3D-v1 passes check_env, is deterministic for a seed, and agrees with 2-D plans."""

from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import lfo.envs  # noqa: F401  (registers the envs)
from lfo.core.angles import wrap_quarter
from lfo.evaluate.rules import RuleProgress, evaluate
from lfo.sim2d import Sim2D, Table
from lfo.sim2d.table import random_layouts
from lfo.sim3d.physics import execute_demonstration
from lfo.sim3d.scene import Scene


def test_check_env_without_warnings():
    env = gym.make("lfo/Slide3D-v1", action="around")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)
    assert env.action_space == gym.make("lfo/Slide2D-v1").action_space
    assert env.observation_space == gym.make("lfo/Slide2D-v1").observation_space


def _rollout(seed: int) -> tuple[list, list]:
    env = gym.make("lfo/Slide3D-v1", action="past")
    env.action_space.seed(seed)
    obs, _ = env.reset(seed=seed)
    observations, rewards = [obs], []
    for _ in range(3):
        obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
        observations.append(obs)
        rewards.append(reward)
        assert np.all(np.isfinite(obs)) and info["frames"] >= 0
        if terminated:
            break
    return observations, rewards


def test_seeded_runs_deterministic():
    a, b = _rollout(7), _rollout(7)
    assert all(np.array_equal(x, y) for x, y in zip(a[0], b[0])) and a[1] == b[1]


def test_step_records_reached_pose_and_off_table_refused():
    env = gym.make("lfo/Slide3D-v1", action="closer").unwrapped
    env.reset(seed=0)
    target = np.array([0.1, -0.2, 0.2])
    if np.hypot(*(env.poses[1, :2] - target[:2])) < 0.25:
        target[:2] = -target[:2]
    _, _, _, _, info = env.step(env.action_of(target))
    assert info["ok"]
    assert np.hypot(*(np.array(info["reached"][:2]) - target[:2])) < 0.005
    assert env.steps[-1].to == pytest.approx(info["reached"])
    before = env.poses.copy()
    _, reward, _, _, info = env.step(np.array([1.0, 1.0, 0.0], np.float32))  # the table corner: off the top
    assert not info["ok"] and reward < 0 and np.array_equal(env.poses, before)
    demo = env.demonstration("test")
    assert demo.sim == "3d" and demo.frames.shape[1:] == (2, 3) and len(demo.steps) == 2


@pytest.mark.parametrize("action", ["closer", "past", "around"])
def test_2d_plan_executed_in_3d_agrees(action):
    from lfo.agents.greedy import GreedyAgent

    sim, scene = Sim2D(Table()), Scene.build()
    for i, layout in enumerate(random_layouts(2, seed=11)):
        demo2 = GreedyAgent(max_steps=4).perform(layout, RuleProgress(action), sim, np.random.default_rng(i))
        demo3 = execute_demonstration(demo2, scene)
        p2, p3 = demo2.poses()[-1][demo2.moving], demo3.frames[-1][demo3.moving]
        assert np.hypot(*(p2[:2] - p3[:2])) < 0.01, f"{action} layout {i}: {p2} vs {p3}"
        assert abs(math.degrees(wrap_quarter(p2[2] - p3[2]))) < 3
        assert abs(evaluate(demo2, action) - evaluate(demo3, action)) <= 0.5
        assert all(s3.to[:2] == pytest.approx(s2.to[:2], abs=0.01) for s2, s3 in zip(demo2.steps, demo3.steps))


def test_v1_reads_progress_after_rest_on_the_physics_poses():
    """Slide3D-v1 reads a move's progress as Slide2D-v1 does: settle frames at the poses physics left."""
    import torch

    from lfo.envs.slide2d_v1 import SETTLE
    from lfo.models.encoding import FeatureEncoder
    from lfo.models.progress import ProgressModel, build_net

    torch.manual_seed(0)
    enc = FeatureEncoder("qual")
    model = ProgressModel(build_net(enc, {"hidden": 16, "layers": 1, "sweep": False, "ensemble": 1}), enc, "closer")
    env = gym.make("lfo/Slide3D-v1", progress=model).unwrapped
    assert env.settle == SETTLE
    env.reset(seed=0)
    before = env._state
    _, reward, _, _, info = env.step(env.action_of(np.array([0.0, 0.0, 0.0])))
    assert info["ok"]
    rest = np.repeat(env.poses[None, None], SETTLE, axis=1)
    assert info["progress"] == pytest.approx(float(model.extend(env._state, rest)[0][0]), abs=1e-6)
    assert env._state is not before
