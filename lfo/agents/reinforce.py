"""REINFORCE with a learned baseline, on lock-step batches of episodes.

Per update (:class:`~lfo.agents.policy.Rollout` of ``batch`` episodes of ``max_moves`` moves):

    G_t  = sum_{k >= t} gamma^(k - t) r_k            (the return still to come, per episode)
    A_t  = G_t - V(s_t)                              (normalised over the batch's live moves)
    loss = -mean(log pi(a_t | s_t) A_t) - entropy * mean(H[pi(. | s_t)]) + 0.5 mean((V(s_t) - G_t)^2)

With ``gamma`` = 1 the rewards (progress gains) telescope: ``G_t`` is the progress the episode
still gains after move t, so the policy is pushed towards what ends highest, and the baseline
(which sees the move count and the progress so far) takes out what the state already decides.
"""

from __future__ import annotations

from lfo.agents.policy import PolicyAgent


class ReinforceAgent(PolicyAgent):
    """Monte-Carlo policy gradient with a learned state-value baseline."""

    kind = "reinforce"

    def loss(self, ro):
        import torch

        g = torch.zeros_like(ro.reward)
        run = torch.zeros_like(ro.reward[0])
        for t in reversed(range(len(ro.reward))):
            run = ro.reward[t] + self.gamma * run * ro.alive[t]
            g[t] = run
        v = self.value(ro.obs).squeeze(-1)
        pi_loss, logs = self.policy_terms(ro, (g - v).detach())
        m = ro.alive.bool()
        v_loss = 0.5 * ((v - g)[m] ** 2).mean()
        return pi_loss + v_loss, {**logs, "value_loss": float(v_loss.detach())}
