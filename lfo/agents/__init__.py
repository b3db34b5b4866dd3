"""Agents that perform an action in the 2-D simulator, using a progress function as reward.

``lfo.agents.make(name, **kw)``; ``lfo.agents.names()`` lists them. Every agent has
``perform(layout, model, sim, rng, time_budget) -> Demonstration``; the policy-gradient ones
also ``fit(model, sim, seconds)`` and keep their average-return ``curve``.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import typing
from functools import cache
from typing import Any, Optional

from lfo.agents.base import Agent
from lfo.utils.errors import InputError

#: name -> (module, class, the arguments the name fixes). Classes are imported when first asked
#: for: the policy-gradient agents import torch, which a search agent's run need not pay for.
_CLASSES: dict[str, tuple[str, str, dict]] = {
    "greedy_continuous": ("greedy", "GreedyAgent", {"discrete": False}),
    "greedy_discrete": ("greedy", "GreedyAgent", {"discrete": True}),
    "lookahead_continuous": ("lookahead", "LookaheadAgent", {"discrete": False}),
    "lookahead_discrete": ("lookahead", "LookaheadAgent", {"discrete": True}),
    "reinforce_continuous": ("reinforce", "ReinforceAgent", {"discrete": False}),
    "reinforce_discrete": ("reinforce", "ReinforceAgent", {"discrete": True}),
    "actor_critic_continuous": ("actor_critic", "ActorCriticAgent", {"discrete": False}),
    "actor_critic_discrete": ("actor_critic", "ActorCriticAgent", {"discrete": True}),
}


def _key(name: str) -> str:
    key = str(name).strip().lower().replace("-", "_")
    if key not in _CLASSES:
        raise InputError(f"unknown agent {name!r}; expected one of {', '.join(_CLASSES)}")
    return key


def agent_class(name: str) -> tuple[type, dict]:
    """The class behind an agent name and the arguments the name fixes (imported on first use)."""
    module, cls, fixed = _CLASSES[_key(name)]
    return getattr(importlib.import_module(f"lfo.agents.{module}"), cls), fixed

#: The agent a caller gets when it names none (``lfo.train``'s default agent is chosen in
#: ``tasks/train.yaml``; it is look-ahead continuous there too).
DEFAULT = "lookahead_continuous"
#: Arguments a caller sets rather than a config (``seed``: the run's seed).
_NOT_CONFIG = ("self", "discrete", "seed")


def names() -> list[str]:
    """Registered agent names."""
    return list(_CLASSES)


def make(name: str, **kw) -> Agent:
    """Build a registered agent; an unknown name raises InputError listing the known ones."""
    cls, fixed = agent_class(name)
    try:
        return cls(**fixed, **kw)
    except TypeError as exc:
        raise InputError(f"agent {name!r}: bad parameters {sorted(kw)} ({exc})") from None


def _config_type(hint: Any) -> Any:
    """A type OmegaConf can check for an argument's annotation: int, float, bool, str, Optional of
    one of them, else Any (a number or a mapping, say)."""
    basic = (int, float, bool, str)
    if hint in basic:
        return hint
    args = typing.get_args(hint)
    if type(None) in args and len(args) == 2:
        inner = next(a for a in args if a is not type(None))
        if inner in basic:
            return Optional[inner]
    return Any


@cache
def params_schema(name: str) -> type:
    """A dataclass of the agent's settings: its class's arguments, their types and defaults (the
    one source of them), for Hydra to check ``agent.params`` against."""
    cls, _ = agent_class(name)
    hints = typing.get_type_hints(cls.__init__)
    fields = []
    for p in inspect.signature(cls.__init__).parameters.values():
        if p.name in _NOT_CONFIG or p.kind in (p.VAR_KEYWORD, p.VAR_POSITIONAL):
            continue
        default = p.default
        if isinstance(default, (dict, list)):
            spec = dataclasses.field(default_factory=lambda d=default: type(d)(d))
        else:
            spec = dataclasses.field(default=default)
        fields.append((p.name, _config_type(hints.get(p.name, Any)), spec))
    return dataclasses.make_dataclass(f"{cls.__name__}Params", fields)


__all__ = ["Agent", "DEFAULT", "agent_class", "make", "names", "params_schema"]
