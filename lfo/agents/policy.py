"""What the policy-gradient agents share: the env they train in, training, acting, their files.

torch (and the networks, :mod:`lfo.agents.policy_nets`) is imported inside the methods that use
it: naming a policy agent (``agent=reinforce_continuous``) must not cost a torch import before
the command has checked its inputs (docs/limits.md).

The policies act in ``lfo/Slide2D-v1`` exactly as any user's agent would (continuous Box or
discrete grid actions) and take its reward (the progress gain). After training, ``perform``
runs the policy's most likely action each step.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from gymnasium.wrappers import TimeLimit
from tqdm import tqdm

if TYPE_CHECKING:
    import torch

from lfo.agents.base import Agent
from lfo.envs.slide2d_v1 import Slide2DEnv
from lfo.utils import atomic
from lfo.utils.errors import InputError


class PolicyAgent(Agent):
    """Base of the policy-gradient agents: builds the env, trains on it, performs with the policy.

    Args:
        discrete: discrete grid actions (categorical policy) instead of continuous (Gaussian).
        hidden: width of the MLPs.
        lr: Adam learning rate.
        gamma: discount (default: the subclass's ``default_gamma``).
        batch: episodes per update.
        max_moves: moves per episode (the TimeLimit).
        train_seconds: default training budget when ``perform`` finds the agent untrained.
        seed: seed of the networks and the training layouts.
    """

    learns = True
    kind = "pg"
    default_gamma = 0.99

    def __init__(self, discrete: bool = False, hidden: int = 64, lr: float = 3e-3, gamma: float | None = None,
                 batch: int = 16, max_moves: int = 10, train_seconds: float = 60.0, seed: int = 0):
        self.discrete = bool(discrete)
        self.hidden, self.lr = int(hidden), float(lr)
        self.gamma = float(self.default_gamma if gamma is None else gamma)
        self.batch, self.max_moves = int(batch), int(max_moves)
        self.train_seconds, self.seed = float(train_seconds), int(seed)
        self.name = f"{self.kind}-{'discrete' if discrete else 'continuous'}"
        self.policy = None
        self.curve: list[dict] = []
        self._model_id = None

    def make_env(self, model, sim) -> TimeLimit:
        env = Slide2DEnv(action=model.action, progress=model, discrete=self.discrete, speed=sim.speed,
                         table=sim.table.extent, block_size=sim.block_size, fps=sim.fps)
        return TimeLimit(env, max_episode_steps=self.max_moves)

    def build(self, env) -> None:
        import torch

        from lfo.agents.policy_nets import CategoricalPolicy, GaussianPolicy, mlp

        torch.manual_seed(self.seed)
        n_obs = env.observation_space.shape[0]
        if self.discrete:
            self.policy = CategoricalPolicy(n_obs, env.action_space.n, self.hidden)
        else:
            self.policy = GaussianPolicy(n_obs, env.action_space.shape[0], self.hidden)
        self.value = mlp(n_obs, 1, self.hidden)

    def fit(self, model, sim, seconds: float | None = None, max_episodes: int | None = None,
            progress_bar: bool = False) -> list[dict]:
        """Train on the env with ``model``'s reward for ``seconds``; return the average-return curve."""
        import torch

        torch.set_num_threads(1)
        env = self.make_env(model, sim)
        self.build(env)
        self.curve = self.train(env, float(seconds if seconds is not None else self.train_seconds), max_episodes,
                                progress_bar)
        self._model_id = id(model)
        return self.curve

    def train(self, env, seconds: float, max_episodes: int | None, progress_bar: bool) -> list[dict]:
        """Updates of ``batch`` sampled episodes each, one Adam step on :meth:`loss` per update,
        until ``seconds`` (or ``max_episodes``); returns the average-return curve."""
        import torch

        opt = torch.optim.Adam([*self.policy.parameters(), *self.value.parameters()], lr=self.lr)
        curve, episodes, t0 = [], 0, time.perf_counter()
        bar = tqdm(total=round(seconds), desc=self.name, unit="s", disable=not progress_bar, leave=False)
        while time.perf_counter() - t0 < seconds and (max_episodes is None or episodes < max_episodes):
            episodes_batch = []
            for _ in range(self.batch):
                episodes_batch.append(rollout(self, env, seed=self.seed * 1_000_003 + episodes))
                episodes += 1
            loss = self.loss(episodes_batch)
            opt.zero_grad()
            loss.backward()
            opt.step()
            curve.append({"episodes": episodes, "seconds": round(time.perf_counter() - t0, 3),
                          "return": float(np.mean([sum(tr["rew"]) for tr in episodes_batch]))})
            bar.n = min(round(time.perf_counter() - t0), bar.total)
            bar.refresh()
        bar.close()
        return curve

    def loss(self, episodes: list[dict]) -> torch.Tensor:
        """The policy + value loss of one batch of :func:`rollout` episodes."""
        raise NotImplementedError(f"{type(self).__name__} must implement loss()")

    def act(self, obs: np.ndarray, sample: bool = True):
        """One action (and its log-probability tensor when sampling)."""
        import torch

        o = torch.as_tensor(obs, dtype=torch.float32)
        if not sample:
            with torch.no_grad():
                a = self.policy.mode(o)
            return (int(a) if self.discrete else a.numpy()), None
        d = self.policy.dist(o)
        a = d.sample()
        return (int(a) if self.discrete else a.numpy()), d.log_prob(a)

    def perform(self, layout, model, sim, rng, time_budget=None):
        """Run the trained policy's most likely action per move (trains first if untrained)."""
        if self.policy is None or self._model_id != id(model):
            self.fit(model, sim)
        t0 = time.perf_counter()
        env = self.make_env(model, sim)
        obs, info = env.reset(seed=int(rng.integers(2**31)), options={"layout": layout})
        stalls = 0
        while True:
            a, _ = self.act(obs, sample=False)
            obs, r, term, trunc, info = env.step(a)
            stalls = stalls + 1 if info["progress_gain"] <= 1e-4 else 0
            if term or trunc or stalls >= 2 or (time_budget and time.perf_counter() - t0 > time_budget):
                break
        return env.unwrapped.demonstration(self.name, seconds=round(time.perf_counter() - t0, 6))

    def state_dict(self) -> dict:
        """Policy and value weights (for ``torch.save``; load with ``weights_only=True``)."""
        return {"policy": self.policy.state_dict(), "value": self.value.state_dict()}


def rollout(agent: PolicyAgent, env, seed: int):
    """One sampled episode: lists of obs, log-probs, rewards, next obs, terminated flags."""
    obs, _ = env.reset(seed=seed)
    traj = {"obs": [], "logp": [], "rew": [], "next": [], "term": []}
    done = False
    while not done:
        a, logp = agent.act(obs, sample=True)
        nxt, r, term, trunc, _ = env.step(a)
        traj["obs"].append(obs)
        traj["logp"].append(logp)
        traj["rew"].append(r)
        traj["next"].append(nxt)
        traj["term"].append(term)
        obs, done = nxt, term or trunc
    return traj


def load_policy(agent: PolicyAgent, path, model, sim) -> PolicyAgent:
    """Load weights saved from :meth:`PolicyAgent.state_dict` into ``agent`` for ``model``."""
    import torch

    from lfo.utils.weights_file import check_weights_file

    check_weights_file(path)  # a mapping of finite tensors (a truncated or NaN file refused here)
    env = agent.make_env(model, sim)
    agent.build(env)
    try:
        sd = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many types for a truncated or corrupt file
        text = str(exc).strip()
        raise InputError(f"unreadable policy: {text.splitlines()[0] if text else type(exc).__name__}", path) from None
    if not (isinstance(sd, dict) and isinstance(sd.get("policy"), dict) and isinstance(sd.get("value"), dict)):
        raise InputError("not a saved policy (expected the policy's and value's weights)", path)
    try:
        agent.policy.load_state_dict(sd["policy"])
        agent.value.load_state_dict(sd["value"])
    except RuntimeError as exc:
        raise InputError(f"policy does not fit the agent: {str(exc).splitlines()[0]}", path) from None
    agent._model_id = id(model)
    return agent


def save_policy(agent: PolicyAgent, folder: Path, name: str) -> None:
    """``folder/<name>.pt`` (the policy's and value's state dicts) beside ``<name>.json`` (its shape), atomically."""
    import torch

    folder.mkdir(parents=True, exist_ok=True)
    with atomic.atomic_path(folder / f"{name}.pt") as tmp:
        torch.save(agent.state_dict(), tmp)
    atomic.write_json(folder / f"{name}.json", {"agent": name, "discrete": agent.discrete, "hidden": agent.hidden,
                                                 "max_moves": agent.max_moves, "seed": agent.seed})
