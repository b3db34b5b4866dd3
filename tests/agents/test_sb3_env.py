"""SB3 trains on the same vectorised env the project's policies use (the reference runs need it)."""

import numpy as np
import pytest

from lfo.agents.sb3_env import SB3VecEnv
from lfo.envs.slide2d_vector import Slide2DVectorEnv


def test_sb3_sees_the_episode_ends_and_their_final_observations():
    venv = SB3VecEnv(Slide2DVectorEnv(3, action="closer", max_moves=2))
    venv.seed(0)
    first = venv.reset()
    assert first.shape == (3, 19)
    venv.step_async(np.zeros((3, 3)))
    _, _, done, infos = venv.step_wait()
    assert not done.any() and infos == [{}, {}, {}]
    venv.step_async(np.zeros((3, 3)))
    obs, reward, done, infos = venv.step_wait()
    assert done.all() and reward.dtype == np.float32
    for i in range(3):
        assert infos[i]["TimeLimit.truncated"] is True
        assert infos[i]["terminal_observation"][15] == 1.0  # both moves made, in the ended episode
    assert np.all(obs[:, 15] == 0.0)  # the new episodes start


def test_sb3_refuses_a_vector_env_without_autoreset():
    with pytest.raises(ValueError, match="same-step autoreset"):
        SB3VecEnv(Slide2DVectorEnv(2, autoreset=False))


def test_ppo_learns_a_few_updates_on_it():
    from stable_baselines3 import PPO

    venv = SB3VecEnv(Slide2DVectorEnv(4, action="closer", max_moves=3))
    ppo = PPO("MlpPolicy", venv, n_steps=6, batch_size=12, n_epochs=1, seed=0, device="cpu")
    ppo.learn(total_timesteps=48)
    assert ppo.num_timesteps == 48
    act, _ = ppo.predict(venv.reset(), deterministic=True)
    assert act.shape == (4, 3)
