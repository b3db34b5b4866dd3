"""One-step actor-critic: the TD error with the *next* state's value as the advantage.

Per update, over the transitions of ``batch`` sampled episodes:

    delta_t = r_t + gamma * V(s_{t+1}) * (1 - terminated_t) - V(s_t)
    loss    = -mean(log pi(a_t | s_t) * delta_t.detach()) + 0.5 * mean(delta_t^2)

``V(s_{t+1})`` is bootstrapped on time-limit truncation (the episode did not really end) and
zero only on termination. (The original's continuous actor-critic used V(s) where V(s') belongs.)
"""

from __future__ import annotations

import numpy as np

from lfo.agents.policy import PolicyAgent


class ActorCriticAgent(PolicyAgent):
    """Advantage actor-critic with one-step TD targets."""

    kind = "actor-critic"

    def loss(self, episodes):
        import torch

        def cat(key):
            return [x for tr in episodes for x in tr[key]]

        o = torch.as_tensor(np.asarray(cat("obs")), dtype=torch.float32)
        o2 = torch.as_tensor(np.asarray(cat("next")), dtype=torch.float32)
        r = torch.as_tensor(cat("rew"), dtype=torch.float32)
        done = torch.as_tensor(cat("term"), dtype=torch.float32)
        v = self.value(o).squeeze(-1)
        with torch.no_grad():
            v_next = self.value(o2).squeeze(-1)  # V(s'), the correct bootstrap
        delta = r + self.gamma * v_next * (1.0 - done) - v
        adv = delta.detach()
        adv = (adv - adv.mean()) / (adv.std() + 1e-6)
        return -(torch.stack(cat("logp")) * adv).mean() + 0.5 * (delta ** 2).mean()
