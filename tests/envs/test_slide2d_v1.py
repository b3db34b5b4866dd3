"""lfo/Slide2D-v1: progress read after the scene has rested (settle frames), on a copy of the state."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env

import lfo.envs  # noqa: F401  (registers the ids)
from lfo.agents.scoring import SETTLE as AGENTS_SETTLE
from lfo.core.layouts import Layout
from lfo.envs import slide2d_v0, slide2d_v1
from lfo.models.encoding import FeatureEncoder
from lfo.models.progress import ProgressModel, build_net

LAYOUT = Layout(np.array([[-0.4, 0.0, 0.0], [0.3, 0.0, 0.0]]), 0)


def _model(seed: int = 0) -> ProgressModel:
    """An untrained LSTM: its outputs depend on every frame, so rest frames change what it says."""
    torch.manual_seed(seed)
    enc = FeatureEncoder("qual")
    return ProgressModel(build_net(enc, {"hidden": 16, "layers": 1, "sweep": False, "ensemble": 1}), enc, "closer")


def _rest(poses: np.ndarray, n: int) -> np.ndarray:
    return np.repeat(np.asarray(poses, float)[None, None], n, axis=1)


def test_registered_and_passes_env_checker():
    env = gym.make("lfo/Slide2D-v1", action="around")
    assert isinstance(env.unwrapped, slide2d_v1.Slide2DEnv) and env.unwrapped.settle == slide2d_v1.SETTLE
    with pytest.warns(DeprecationWarning, match="out of date"):  # Gymnasium points v0 users at v1
        assert gym.make("lfo/Slide2D-v0").unwrapped.settle == 0
    assert slide2d_v1.SETTLE == AGENTS_SETTLE  # the env reads moves as the search agents do
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)


def test_progress_is_read_after_rest_and_the_episode_goes_on_from_the_move():
    model = _model()
    env = slide2d_v1.Slide2DEnv(progress=model)
    obs, info = env.reset(seed=0, options={"layout": LAYOUT})
    start = model.begin(LAYOUT.blocks[None], 0)
    SETTLE = slide2d_v1.SETTLE
    settled = float(model.extend(start, _rest(LAYOUT.blocks, SETTLE))[0][0])
    one_frame = float(np.asarray(start.progress).reshape(-1)[0])
    assert info["progress"] == pytest.approx(settled, abs=1e-6) and obs[15] == pytest.approx(settled, abs=1e-6)
    assert abs(settled - one_frame) > 1e-4  # what v0 reports differs
    v0 = slide2d_v0.Slide2DEnv(progress=model)
    assert v0.reset(seed=0, options={"layout": LAYOUT})[1]["progress"] == pytest.approx(one_frame, abs=1e-6)

    target = np.array([0.0, 0.0, 0.0])
    obs, r, term, trunc, info = env.step(env.action_of(target))
    _, r0, _, _, info0 = v0.step(v0.action_of(target))
    segs, _ = env.sim.move_frames(LAYOUT.blocks, 0, target[None])
    prog, state = model.extend(start, segs)  # the state the episode goes on from: the move's own frames
    after = float(model.extend(state, _rest(env.poses, SETTLE))[0][0])
    assert info["progress"] == pytest.approx(after, abs=1e-6)
    assert r == pytest.approx(after - settled, abs=1e-6)
    assert info0["progress"] == pytest.approx(float(prog[0]), abs=1e-6) and r0 == pytest.approx(float(prog[0]) - one_frame, abs=1e-6)
    assert np.allclose(np.asarray(env.unwrapped._state.recurrent[0]), np.asarray(state.recurrent[0]))
    assert env.demonstration().steps[-1].progress == pytest.approx(after, abs=1e-6)


def test_rule_progress_is_the_same_in_both_versions():
    rng_targets = np.random.default_rng(5).uniform(-1, 1, (6, 3)).astype(np.float32)
    runs = []
    for env in (slide2d_v0.Slide2DEnv(action="past"), slide2d_v1.Slide2DEnv(action="past")):
        _, info = env.reset(seed=1, options={"layout": LAYOUT})
        out = [info["progress"]]
        for a in rng_targets:
            out.append(env.step(a)[1])
        runs.append(out)
    assert np.allclose(runs[0], runs[1])


def test_settle_must_not_be_negative():
    with pytest.raises(ValueError, match="settle"):
        slide2d_v1.Slide2DEnv(settle=-1)
