"""Stable-Baselines3 on the same vectorised env, reward and budget as the project's policies.

SB3 takes its own ``VecEnv`` interface, not Gymnasium's vector API; :class:`SB3VecEnv` presents a
:class:`~lfo.envs.slide2d_vector.Slide2DVectorEnv` (same-step autoreset) that way, so SB3's PPO and
SAC see exactly the observation, moves and reward the REINFORCE and actor-critic agents train on
(``scripts/sb3_reference.py`` runs them; docs/agents.md has the table).
"""

from __future__ import annotations

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv

from lfo.envs.slide2d_vector import Slide2DVectorEnv


class SB3VecEnv(VecEnv):
    """A same-step-autoreset :class:`Slide2DVectorEnv` behind SB3's ``VecEnv`` methods."""

    def __init__(self, env: Slide2DVectorEnv):
        if env.metadata["autoreset_mode"].value != "SameStep":
            raise ValueError("SB3VecEnv needs the vector env's same-step autoreset (autoreset=True)")
        self.env = env
        self._actions = None
        self._seed = None
        super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)

    def reset(self):
        obs, _ = self.env.reset(seed=self._seed)
        self._seed = None
        return obs

    def step_async(self, actions) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self):
        obs, reward, terminated, truncated, info = self.env.step(self._actions)
        done = terminated | truncated
        infos = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(done):
            infos[i] = {"terminal_observation": info["final_obs"][i], "TimeLimit.truncated": bool(truncated[i])}
        return obs, reward.astype(np.float32), done, infos

    def seed(self, seed: int | None = None):
        self._seed = seed
        return [seed] * self.num_envs

    def close(self) -> None:
        pass

    def get_attr(self, attr_name, indices=None):
        return [getattr(self.env, attr_name)] * len(self._get_indices(indices))

    def set_attr(self, attr_name, value, indices=None) -> None:
        setattr(self.env, attr_name, value)

    def env_method(self, method_name, *args, indices=None, **kwargs):
        return [getattr(self.env, method_name)(*args, **kwargs)] * len(self._get_indices(indices))

    def env_is_wrapped(self, wrapper_class, indices=None):
        return [False] * len(self._get_indices(indices))
