"""How an ensemble's members share one recurrent state and one output (progress and views models).

The members' ``h`` / ``c`` lie side by side on the last axis, so a batch of states for k
members is one tensor pair, gathered and expanded like one network's; anything after them in
the state tuple (the swept bearing) is the same for every member and carried once.
"""

from __future__ import annotations

import torch


def member_states(hc, k: int) -> list:
    """Each member's recurrent state from an ensemble's (members' h / c side by side; the sweep shared)."""
    if hc is None:
        return [None] * k
    parts = (hc[0].chunk(k, -1), hc[1].chunk(k, -1))
    return [(parts[0][j], parts[1][j], *hc[2:]) for j in range(k)]


def mean_of(outs: list) -> tuple:
    """An ensemble's output from its members' (logit, state): the logit of the mean progress, the states joined."""
    p = torch.stack([torch.sigmoid(logit) for logit, _ in outs]).mean(0).clamp(1e-6, 1 - 1e-6)
    rest = tuple(outs[-1][1][2:])
    return torch.logit(p), (torch.cat([o[1][0] for o in outs], -1), torch.cat([o[1][1] for o in outs], -1), *rest)
