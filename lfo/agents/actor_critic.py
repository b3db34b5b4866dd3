"""One-step actor-critic: the TD error with the *next* state's value as the advantage.

Per update, over the transitions of ``batch`` sampled episodes:

    delta_t = r_t + gamma * V(s_{t+1}) * (1 - terminated_t) - V(s_t)
    loss    = -mean(log pi(a_t | s_t) * delta_t.detach()) + 0.5 * mean(delta_t^2)

``V(s_{t+1})`` is bootstrapped on time-limit truncation (the episode did not really end) and
zero only on termination. (The original's continuous actor-critic used V(s) where V(s') belongs.)
"""

from __future__ import annotations

import time

import numpy as np
import torch
from tqdm import tqdm

from lfo.agents.policy import PolicyAgent, rollout


class ActorCriticAgent(PolicyAgent):
    """Advantage actor-critic with one-step TD targets."""

    kind = "actor-critic"

    def train(self, env, seconds, max_episodes, progress_bar):
        opt = torch.optim.Adam([*self.policy.parameters(), *self.value.parameters()], lr=self.lr)
        curve, episodes, t0 = [], 0, time.perf_counter()
        bar = tqdm(total=round(seconds), desc=self.name, unit="s", disable=not progress_bar, leave=False)
        while time.perf_counter() - t0 < seconds and (max_episodes is None or episodes < max_episodes):
            obs, nxt, rew, term, logps, totals = [], [], [], [], [], []
            for _ in range(self.batch):
                tr = rollout(self, env, seed=self.seed * 1_000_003 + episodes)
                episodes += 1
                obs += tr["obs"]
                nxt += tr["next"]
                rew += tr["rew"]
                term += tr["term"]
                logps += tr["logp"]
                totals.append(sum(tr["rew"]))
            o = torch.as_tensor(np.asarray(obs), dtype=torch.float32)
            o2 = torch.as_tensor(np.asarray(nxt), dtype=torch.float32)
            r = torch.as_tensor(rew, dtype=torch.float32)
            done = torch.as_tensor(term, dtype=torch.float32)
            v = self.value(o).squeeze(-1)
            with torch.no_grad():
                v_next = self.value(o2).squeeze(-1)  # V(s'), the correct bootstrap
            delta = r + self.gamma * v_next * (1.0 - done) - v
            adv = delta.detach()
            adv = (adv - adv.mean()) / (adv.std() + 1e-6)
            loss = -(torch.stack(logps) * adv).mean() + 0.5 * (delta ** 2).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()
            curve.append({"episodes": episodes, "seconds": round(time.perf_counter() - t0, 3),
                          "return": float(np.mean(totals))})
            bar.n = min(round(time.perf_counter() - t0), bar.total)
            bar.refresh()
        bar.close()
        return curve
