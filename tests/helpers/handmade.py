"""Hand-made demonstrations for the model tests: straight toward / away, past, around, next to.

Numpy geometry only (no capture, no synthetic sessions): a static block B near the table
centre, the mover A sliding along a smooth (ease-in/out) path during the span, idle margins of
15 frames either side, and millimetre sensor noise -- the shape of a captured demonstration.
"""

from __future__ import annotations

import math

import numpy as np

from lfo.core.actions import ACTIONS, sentence_for
from lfo.core.constants import BLOCK_SIZE
from lfo.core.demonstration import Demonstration

MARGIN = 15


def _path(action: str, rng: np.random.Generator, b: np.ndarray, n: int) -> np.ndarray:
    """Mover centres (n, 2) for ``action`` around static centre ``b``."""
    s = 0.5 - 0.5 * np.cos(np.pi * np.linspace(0, 1, n))  # ease in/out, 0 -> 1
    a0 = rng.uniform(0, 2 * math.pi)
    u = np.array([math.cos(a0), math.sin(a0)])
    perp = np.array([-u[1], u[0]])
    if action == "closer":
        r0, r1 = rng.uniform(0.45, 0.6), rng.uniform(0.26, 0.32)
        r = r0 + (r1 - r0) * s
        return b + r[:, None] * u
    if action == "away":
        r0, r1 = rng.uniform(0.22, 0.3), rng.uniform(0.5, 0.62)
        r = r0 + (r1 - r0) * s
        return b + r[:, None] * u
    if action == "next_to":
        r0 = rng.uniform(0.45, 0.6)
        end = b + 1.15 * BLOCK_SIZE * perp
        start = b + r0 * u
        return start + (end - start) * s[:, None]
    if action == "past":
        off = rng.uniform(0.18, 0.25)  # B on the mover's right, as one performer would do it
        half = rng.uniform(0.35, 0.45)
        start, end = b - half * u + off * perp, b + half * u + off * perp
        return start + (end - start) * s[:, None]
    if action == "around":
        r = rng.uniform(0.26, 0.34)
        ang = a0 + rng.uniform(1.6, 1.9) * math.pi * s  # counter-clockwise, one performer's habit
        return b + r * np.stack([np.cos(ang), np.sin(ang)], 1)
    raise ValueError(action)


def make_demo(action: str, rng: np.random.Generator, moving: int = 0, frame0: int = 100) -> Demonstration:
    """One captured-like demonstration of ``action`` (frames, span in source, names)."""
    n = int(rng.integers(45, 80))
    b = rng.uniform(-0.15, 0.15, 2)
    path = _path(action, rng, b, n)
    yaw0, yaw1 = rng.uniform(-0.7, 0.7, 2)
    t = 2 * MARGIN + n
    frames = np.zeros((t, 2, 3))
    static = 1 - moving
    frames[:, static, :2] = b
    frames[:, static, 2] = rng.uniform(-0.7, 0.7)
    if action == "next_to":  # side by side: B faces the mover's end square on, and A ends square with B
        side = path[-1] - b
        frames[:, static, 2] = yaw1 = math.atan2(side[1], side[0])
    mover = np.concatenate([np.repeat(path[:1], MARGIN, 0), path, np.repeat(path[-1:], MARGIN, 0)])
    frames[:, moving, :2] = mover
    frames[:, moving, 2] = np.interp(np.arange(t), [MARGIN, MARGIN + n - 1], [yaw0, yaw1])
    frames[..., :2] += rng.normal(0, 0.001, (t, 2, 2))
    span = [frame0 + MARGIN, frame0 + MARGIN + n - 1]
    names = ["Shell", "Stella Artois"]
    return Demonstration(
        start=frames[0].copy(), action=action, sentence=sentence_for(action, names[moving], names[static]),
        block_size=BLOCK_SIZE, moving=moving, frames=frames,
        source={"session": f"hand/{action}", "annotation": "a", "span": span, "frame0": frame0}, names=names,
    )


def make_demos(n_per_action: int = 8, seed: int = 0, actions=ACTIONS) -> list[Demonstration]:
    """``n_per_action`` demonstrations of every action, movers alternating 0/1."""
    rng = np.random.default_rng(seed)
    return [make_demo(a, rng, moving=k % 2) for a in actions for k in range(n_per_action)]
