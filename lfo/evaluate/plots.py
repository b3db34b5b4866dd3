"""Report figures: RL average-return curves, per-agent score and time bars, progress along demos.

Every function writes one PNG atomically (matplotlib's Agg backend, no display needed).
"""

from __future__ import annotations

import os
from typing import Mapping, Sequence

import numpy as np

from lfo.utils.atomic import atomic_path


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save(fig, path) -> None:
    with atomic_path(path, suffix=".png") as tmp:
        fig.savefig(tmp, dpi=110, bbox_inches="tight")
    _plt().close(fig)


def smooth(values: Sequence[float], k: int = 5) -> np.ndarray:
    """Trailing moving average over ``k`` points (same length as the input)."""
    v = np.asarray(values, float)
    if len(v) == 0:
        return v
    c = np.cumsum(np.insert(v, 0, 0.0))
    idx = np.arange(1, len(v) + 1)
    lo = np.maximum(0, idx - k)
    return (c[idx] - c[lo]) / (idx - lo)


def rl_curves(curves: Mapping[str, list[dict]], path: str | os.PathLike, title: str = "") -> None:
    """Average return per update against episodes, one line per agent (smoothed, raw faint)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.4, 4))
    for name, curve in curves.items():
        if not curve:
            continue
        x = [c["episodes"] for c in curve]
        y = [c["return"] for c in curve]
        line, = ax.plot(x, smooth(y, max(1, len(y) // 15)), label=name)
        ax.plot(x, y, color=line.get_color(), alpha=0.2, lw=0.8)
    ax.set_xlabel("training episodes")
    ax.set_ylabel("average return (progress gained)")
    ax.set_title(title or "policy-gradient training")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    _save(fig, path)


def bars(values: Mapping[str, float], path: str | os.PathLike, ylabel: str, title: str = "",
         log: bool = False, reference: float | None = None) -> None:
    """One bar per agent (e.g. evaluator score or seconds per demonstration)."""
    plt = _plt()
    names = list(values)
    fig, ax = plt.subplots(figsize=(max(4.0, 0.9 * len(names) + 1.5), 3.8))
    ax.bar(range(len(names)), [values[n] for n in names], color="#4a78b5")
    if reference is not None:
        ax.axhline(reference, color="#c0392b", ls="--", lw=1)
    ax.set_xticks(range(len(names)), names, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel(ylabel)
    if log:
        ax.set_yscale("log")
    ax.set_title(title)
    ax.grid(axis="y", alpha=0.3)
    _save(fig, path)


def progress_along(curves: Mapping[str, np.ndarray], path: str | os.PathLike, fps: float = 30.0,
                   title: str = "") -> None:
    """Progress against time (s) along performed demonstrations, one line each."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.4, 4))
    for label, p in curves.items():
        p = np.asarray(p, float)
        ax.plot(np.arange(len(p)) / fps, p, label=label, lw=1.2)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("progress")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title(title or "progress along performed demonstrations")
    ax.grid(alpha=0.3)
    if len(curves) <= 10:
        ax.legend(fontsize=7)
    _save(fig, path)
