import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import lfo.envs  # noqa: F401  (registers the ids)
from lfo.core.layouts import ConfigSet, Layout, save_configs
from lfo.envs.slide2d_v1 import Slide2DEnv
from lfo.evaluate.rules import RuleProgress


@pytest.mark.parametrize("discrete", [False, True])
def test_passes_env_checker_without_warnings(discrete):
    env = gym.make("lfo/Slide2D-v1", action="around", discrete=discrete, render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=False)


def _run(seed, discrete=False, n=8):
    env = gym.make("lfo/Slide2D-v1", action="past", discrete=discrete)
    obs, _ = env.reset(seed=seed)
    env.action_space.seed(seed)
    out = [obs]
    for _ in range(n):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        out.append(np.append(obs, r))
        if term or trunc:
            break
    return out


@pytest.mark.parametrize("discrete", [False, True])
def test_seeded_runs_are_deterministic(discrete):
    a, b, c = _run(3, discrete), _run(3, discrete), _run(4, discrete)
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not np.array_equal(a[0], c[0])


def test_reward_is_progress_gain_and_terms_in_info():
    env = Slide2DEnv(action="closer", refused_penalty=0.05)
    layout = Layout(np.array([[-0.4, 0.0, 0.0], [0.3, 0.0, 0.0]]), 0)
    obs, info = env.reset(seed=0, options={"layout": layout})
    assert info["progress"] == 0.0 and obs[15] == 0.0
    obs, r, term, trunc, info = env.step(env.action_of(np.array([0.0, 0.0, 0.0])))
    assert info["ok"] and r == pytest.approx(info["progress_gain"]) and r > 0
    expected = RuleProgress("closer").score_poses(env.demonstration().poses()[None], 0)[0, -1]
    assert info["progress"] == pytest.approx(expected)
    assert obs[15] == pytest.approx(info["progress"])
    before = env.poses.copy()
    obs, r, term, trunc, info = env.step(env.action_of(np.array([0.6, 0.0, 0.0])))  # through B: refused
    assert not info["ok"] and r == pytest.approx(-0.05) and info["refused_penalty"] == pytest.approx(-0.05)
    assert np.array_equal(env.poses, before)
    assert env.demonstration().steps[-1].ok is False


def test_terminates_at_threshold_and_truncates_by_time_limit():
    env = gym.make("lfo/Slide2D-v1", action="closer", threshold=0.5)
    layout = Layout(np.array([[-0.4, 0.0, 0.0], [0.3, 0.0, 0.0]]), 0)
    env.reset(seed=0, options={"layout": layout})
    *_, term, trunc, info = env.step(env.unwrapped.action_of(np.array([0.1, 0.0, 0.0])))
    assert term and info["progress"] >= 0.5
    env.reset(seed=0, options={"layout": layout})
    steps, trunc = 0, False
    while not trunc:
        *_, term, trunc, _ = env.step(np.array([-1.0, -1.0, 0.0], np.float32))  # off the table: refused
        steps += 1
        assert not term
    assert steps == env.spec.max_episode_steps == 20


def test_reset_from_configs_file(tmp_path):
    blocks = np.array([[0.1, -0.2, 0.3], [-0.25, 0.05, 0.2]])
    save_configs(tmp_path / "c.json", ConfigSet(0.1524, (-0.762, -0.762, 0.762, 0.762), [Layout(blocks, 1)]))
    env = Slide2DEnv(action="away", layouts=tmp_path / "c.json")
    env.reset(seed=0)
    assert np.allclose(env.poses, blocks) and env.moving == 1
    env.reset(seed=1, options={"layout": 0})
    assert np.allclose(env.poses, blocks)


def test_render_rgb_array():
    env = gym.make("lfo/Slide2D-v1", render_mode="rgb_array")
    env.reset(seed=0)
    img = env.render()
    assert img.dtype == np.uint8 and img.shape[2] == 3 and img.std() > 10


def test_vector_env():
    envs = gym.vector.SyncVectorEnv([lambda: gym.make("lfo/Slide2D-v1", action="around") for _ in range(3)])
    obs, _ = envs.reset(seed=[0, 1, 2])
    assert obs.shape == (3, 16)
    obs, r, term, trunc, info = envs.step(envs.action_space.sample())
    assert r.shape == (3,) and np.all(np.isfinite(obs))
    envs.close()


@pytest.mark.slow
def test_sb3_ppo_trains_with_no_adapter():
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.monitor import Monitor

    torch.set_num_threads(1)
    env = gym.make("lfo/Slide2D-v1", action="closer", discrete=True, max_episode_steps=5)
    model = PPO("MlpPolicy", env, n_steps=256, batch_size=64, n_epochs=4, learning_rate=3e-3, seed=0, verbose=0)
    eval_env = Monitor(gym.make("lfo/Slide2D-v1", action="closer", discrete=True, max_episode_steps=5))
    eval_env.reset(seed=123)
    before, _ = evaluate_policy(model, eval_env, n_eval_episodes=20, deterministic=True)
    model.learn(total_timesteps=3072)
    eval_env.reset(seed=123)
    after, _ = evaluate_policy(model, eval_env, n_eval_episodes=20, deterministic=True)
    assert after > before + 0.05, (before, after)
