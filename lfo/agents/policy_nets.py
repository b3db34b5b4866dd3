"""The policy-gradient agents' networks: small torch MLPs (imported when an agent first builds them,
so that choosing an agent by name does not load torch)."""

from __future__ import annotations

import math

import torch
from torch import nn


def mlp(n_in: int, n_out: int, hidden: int = 64) -> nn.Sequential:
    """Two tanh hidden layers; a small last layer so the policy starts near uniform."""
    net = nn.Sequential(nn.Linear(n_in, hidden), nn.Tanh(), nn.Linear(hidden, hidden), nn.Tanh(),
                        nn.Linear(hidden, n_out))
    with torch.no_grad():
        net[-1].weight.mul_(0.01)
        net[-1].bias.zero_()
    return net


class SquashedGaussianPolicy(nn.Module):
    """A Gaussian on ``u`` squashed by ``tanh`` into the [-1, 1]^n move box (as SAC's actor).

    The rollouts keep the unsquashed sample ``u``: its log-probability under the Gaussian, less
    ``sum log(1 - tanh(u)^2)``, is the log-probability of the move ``tanh(u)``. The log std is
    learned and state-independent.
    """

    def __init__(self, n_obs: int, n_act: int, hidden: int = 64, log_std: float = math.log(0.25)):
        super().__init__()
        self.mu = mlp(n_obs, n_act, hidden)
        self.log_std = nn.Parameter(torch.full((n_act,), log_std))

    def dist(self, obs: torch.Tensor) -> torch.distributions.Distribution:
        """The Gaussian on the unsquashed ``u``."""
        std = self.log_std.clamp(-5.0, 1.0).exp()
        return torch.distributions.Independent(torch.distributions.Normal(self.mu(obs), std), 1)

    def log_prob(self, obs: torch.Tensor, u: torch.Tensor) -> torch.Tensor:
        return self.dist(obs).log_prob(u) - torch.log1p(-torch.tanh(u) ** 2 + 1e-6).sum(-1)

    def sample(self, obs: torch.Tensor) -> torch.Tensor:
        return self.dist(obs).sample()

    @staticmethod
    def squash(u: torch.Tensor) -> torch.Tensor:
        return torch.tanh(u)

    def mode(self, obs: torch.Tensor) -> torch.Tensor:
        return torch.tanh(self.mu(obs))

    def entropy(self, obs: torch.Tensor) -> torch.Tensor:
        return self.dist(obs).entropy()


class CategoricalPolicy(nn.Module):
    """Logits over the discrete grid cells."""

    def __init__(self, n_obs: int, n_act: int, hidden: int = 64):
        super().__init__()
        self.logits = mlp(n_obs, n_act, hidden)

    def dist(self, obs: torch.Tensor) -> torch.distributions.Distribution:
        return torch.distributions.Categorical(logits=self.logits(obs))

    def log_prob(self, obs: torch.Tensor, a: torch.Tensor) -> torch.Tensor:
        return self.dist(obs).log_prob(a)

    def sample(self, obs: torch.Tensor) -> torch.Tensor:
        return self.dist(obs).sample()

    @staticmethod
    def squash(a: torch.Tensor) -> torch.Tensor:
        return a

    def mode(self, obs: torch.Tensor) -> torch.Tensor:
        return self.logits(obs).argmax(-1)

    def entropy(self, obs: torch.Tensor) -> torch.Tensor:
        return self.dist(obs).entropy()
