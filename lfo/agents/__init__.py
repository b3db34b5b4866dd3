"""Agents that perform an action in the 2-D simulator, using a progress function as reward.

``lfo.agents.make(name, **kw)``; ``lfo.agents.names()`` lists them. Every agent has
``perform(layout, model, sim, rng, time_budget) -> Demonstration``; the policy-gradient ones
also ``fit(model, sim, seconds)`` and keep their average-return ``curve``.
"""

from __future__ import annotations

from typing import Callable

from lfo.agents.actor_critic import ActorCriticAgent
from lfo.agents.base import Agent
from lfo.agents.greedy import GreedyAgent
from lfo.agents.lookahead import LookaheadAgent
from lfo.agents.reinforce import ReinforceAgent
from lfo.utils.errors import InputError

_REGISTRY: dict[str, Callable[..., Agent]] = {
    "greedy_continuous": lambda **kw: GreedyAgent(discrete=False, **kw),
    "greedy_discrete": lambda **kw: GreedyAgent(discrete=True, **kw),
    "lookahead_continuous": lambda **kw: LookaheadAgent(discrete=False, **kw),
    "lookahead_discrete": lambda **kw: LookaheadAgent(discrete=True, **kw),
    "reinforce_continuous": lambda **kw: ReinforceAgent(discrete=False, **kw),
    "reinforce_discrete": lambda **kw: ReinforceAgent(discrete=True, **kw),
    "actor_critic_continuous": lambda **kw: ActorCriticAgent(discrete=False, **kw),
    "actor_critic_discrete": lambda **kw: ActorCriticAgent(discrete=True, **kw),
}

#: The default agent (what ``lfo.train`` reports the target score for).
DEFAULT = "greedy_continuous"


def names() -> list[str]:
    """Registered agent names."""
    return list(_REGISTRY)


def make(name: str, **kw) -> Agent:
    """Build a registered agent; an unknown name raises InputError listing the known ones."""
    key = str(name).strip().lower().replace("-", "_")
    if key not in _REGISTRY:
        raise InputError(f"unknown agent {name!r}; expected one of {', '.join(_REGISTRY)}")
    try:
        return _REGISTRY[key](**kw)
    except TypeError as exc:
        raise InputError(f"agent {name!r}: bad parameters {sorted(kw)} ({exc})") from None


__all__ = ["Agent", "DEFAULT", "make", "names"]
