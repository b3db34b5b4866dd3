"""REINFORCE with a learned baseline: Gaussian policy (continuous) or categorical (discrete).

Per update: sample ``batch`` episodes in ``lfo/Slide2D-v1``, compute each step's discounted
return-to-go ``G_t``, and take one Adam step on

    loss = -mean(log pi(a_t | s_t) * (G_t - V(s_t))) + 0.5 * mean((V(s_t) - G_t)^2)

with the advantage normalised over the batch (the baseline only reduces variance).

The discount defaults to 0.5: the reward is a progress *gain*, so the sum of later gains is
mostly decided by the last move, and a long Monte-Carlo return buries each move's own effect
in the noise of the moves after it (measured on "closer": flat curves at 0.99, rising at 0.5).
"""

from __future__ import annotations

import numpy as np

from lfo.agents.policy import PolicyAgent


class ReinforceAgent(PolicyAgent):
    """Monte-Carlo policy gradient with a learned state-value baseline."""

    kind = "reinforce"
    default_gamma = 0.5

    def loss(self, episodes):
        import torch

        obs, logps, returns = [], [], []
        for tr in episodes:
            g, rtg = 0.0, []
            for r in reversed(tr["rew"]):
                g = r + self.gamma * g
                rtg.append(g)
            returns += rtg[::-1]
            obs += tr["obs"]
            logps += tr["logp"]
        o = torch.as_tensor(np.asarray(obs), dtype=torch.float32)
        g = torch.as_tensor(returns, dtype=torch.float32)
        v = self.value(o).squeeze(-1)
        adv = (g - v).detach()
        adv = (adv - adv.mean()) / (adv.std() + 1e-6)
        return -(torch.stack(logps) * adv).mean() + 0.5 * ((v - g) ** 2).mean()
