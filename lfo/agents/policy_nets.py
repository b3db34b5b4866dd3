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


class GaussianPolicy(nn.Module):
    """Mean ``tanh(mlp(obs))`` in [-1, 1]^3, a learned state-independent log std."""

    def __init__(self, n_obs: int, n_act: int, hidden: int = 64, log_std: float = math.log(0.4)):
        super().__init__()
        self.mu = mlp(n_obs, n_act, hidden)
        self.log_std = nn.Parameter(torch.full((n_act,), log_std))

    def dist(self, obs: torch.Tensor) -> torch.distributions.Distribution:
        return torch.distributions.Independent(torch.distributions.Normal(torch.tanh(self.mu(obs)),
                                                                          self.log_std.exp()), 1)

    def mode(self, obs: torch.Tensor) -> torch.Tensor:
        return torch.tanh(self.mu(obs))


class CategoricalPolicy(nn.Module):
    """Logits over the discrete grid cells."""

    def __init__(self, n_obs: int, n_act: int, hidden: int = 64):
        super().__init__()
        self.logits = mlp(n_obs, n_act, hidden)

    def dist(self, obs: torch.Tensor) -> torch.distributions.Distribution:
        return torch.distributions.Categorical(logits=self.logits(obs))

    def mode(self, obs: torch.Tensor) -> torch.Tensor:
        return self.logits(obs).argmax(-1)
