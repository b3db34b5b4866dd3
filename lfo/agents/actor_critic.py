"""Advantage actor-critic with generalised advantage estimation (GAE), on lock-step batches.

Per update (:class:`~lfo.agents.policy.Rollout` of ``batch`` episodes of ``max_moves`` moves):

    delta_t = r_t + gamma * V(s_{t+1}) * live_{t+1} - V(s_t)
    A_t     = delta_t + gamma * lam * live_{t+1} * A_{t+1}
    loss    = -mean(log pi(a_t | s_t) A_t) - entropy * mean(H) + 0.5 * mean((V(s_t) - (A_t + V(s_t)))^2)

``live_{t+1}`` is 0 where the episode ended at move t (the progress threshold) and after its
last move: the move count is in the observation, so the end after ``max_moves`` is a true end
of the task, not a cut to bootstrap across. ``lam`` = 1 is Monte-Carlo with a baseline; smaller
trusts the critic more. (The original's continuous actor-critic bootstrapped with V(s) where
V(s') belongs.)
"""

from __future__ import annotations

from lfo.agents.policy import PolicyAgent


class ActorCriticAgent(PolicyAgent):
    """Actor-critic: the critic's TD errors, summed by GAE, are the actor's advantages.

    Args:
        lam: the GAE parameter; the others as :class:`~lfo.agents.policy.PolicyAgent`.
    """

    kind = "actor-critic"

    def __init__(self, discrete: bool = False, hidden: int = 64, lr: float = 1e-3, gamma: float = 1.0,
                 lam: float = 0.9, batch: int = 64, max_moves: int = 10, entropy: float = 0.003,
                 warm_start: bool = True, clone_steps: int = 400, curriculum: float = 0.3,
                 train_seconds: float = 60.0, seed: int = 0, mask_off_table: bool = True):
        super().__init__(discrete, hidden, lr, gamma, batch, max_moves, entropy, warm_start, clone_steps,
                         curriculum, train_seconds, seed, mask_off_table)
        self.lam = float(lam)

    def loss(self, ro):
        import torch

        v = self.value(ro.obs).squeeze(-1)
        with torch.no_grad():
            vd = v.detach()
            live_next = torch.cat([ro.alive[1:], torch.zeros_like(ro.alive[:1])])
            v_next = torch.cat([vd[1:], torch.zeros_like(vd[:1])]) * live_next
            delta = ro.reward + self.gamma * v_next - vd
            adv = torch.zeros_like(delta)
            run = torch.zeros_like(delta[0])
            for t in reversed(range(len(delta))):
                run = delta[t] + self.gamma * self.lam * live_next[t] * run
                adv[t] = run
            target = adv + vd
        pi_loss, logs = self.policy_terms(ro, adv)
        m = ro.alive.bool()
        v_loss = 0.5 * ((v - target)[m] ** 2).mean()
        return pi_loss + v_loss, {**logs, "value_loss": float(v_loss.detach())}
