"""The policy-gradient agents' networks: small torch MLPs (imported when an agent first builds them,
so that choosing an agent by name does not load torch)."""

from __future__ import annotations

import math

import numpy as np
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

    def std(self) -> torch.Tensor:
        return self.log_std.clamp(-5.0, 1.0).exp()

    def dist(self, obs: torch.Tensor, mask: torch.Tensor | None = None) -> torch.distributions.Distribution:
        """The Gaussian on the unsquashed ``u`` (``mask`` is the discrete head's; a box has no cells)."""
        return torch.distributions.Independent(torch.distributions.Normal(self.mu(obs), self.std()), 1)

    def log_prob(self, obs: torch.Tensor, u: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        return self.dist(obs).log_prob(u) - torch.log1p(-torch.tanh(u) ** 2 + 1e-6).sum(-1)

    def sample(self, obs: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        return self.dist(obs).sample()

    def noise(self, rng: np.random.Generator) -> np.ndarray:
        """One row of the noise :meth:`draw` turns into a sample: standard normal."""
        return rng.standard_normal(self.log_std.shape[0])

    def draw(self, obs: torch.Tensor, noise: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        """A sample of ``u`` from given noise (the same law as :meth:`sample`): ``mu + std * noise``."""
        return self.mu(obs) + self.std() * noise

    @staticmethod
    def squash(u: torch.Tensor) -> torch.Tensor:
        return torch.tanh(u)

    def mode(self, obs: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        return torch.tanh(self.mu(obs))

    def entropy(self, obs: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        return self.dist(obs).entropy()


class CategoricalPolicy(nn.Module):
    """Logits over the discrete grid cells.

    ``mask`` (bool, the cells' shape; True = allowed) leaves cells out of every method, as
    MaskablePPO does: their logits are set to ``MASKED``, so they are never drawn, the mode never
    names them, and log-probabilities and entropy are those of the distribution over the rest.
    """

    #: The logit of a masked cell: its probability underflows to 0 in float32.
    MASKED = -1e9

    def __init__(self, n_obs: int, n_act: int, hidden: int = 64):
        super().__init__()
        self.logits = mlp(n_obs, n_act, hidden)

    def masked_logits(self, obs: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        logits = self.logits(obs)
        return logits if mask is None else logits.masked_fill(~mask, self.MASKED)

    def dist(self, obs: torch.Tensor, mask: torch.Tensor | None = None) -> torch.distributions.Distribution:
        return torch.distributions.Categorical(logits=self.masked_logits(obs, mask))

    def log_prob(self, obs: torch.Tensor, a: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        return self.dist(obs, mask).log_prob(a)

    def sample(self, obs: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        return self.dist(obs, mask).sample()

    def noise(self, rng: np.random.Generator) -> np.ndarray:
        """One row of the noise :meth:`draw` turns into a sample: standard Gumbel, one per cell."""
        return rng.gumbel(size=self.logits[-1].out_features)

    def draw(self, obs: torch.Tensor, noise: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        """A sample from given noise (the same law as :meth:`sample`): the Gumbel-max trick."""
        return (self.masked_logits(obs, mask) + noise).argmax(-1)

    @staticmethod
    def squash(a: torch.Tensor) -> torch.Tensor:
        return a

    def mode(self, obs: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        return self.masked_logits(obs, mask).argmax(-1)

    def entropy(self, obs: torch.Tensor, mask: torch.Tensor | None = None) -> torch.Tensor:
        return self.dist(obs, mask).entropy()
