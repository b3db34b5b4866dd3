"""Top-down plot of a demonstration, so a person can see that the projection is right.

Both blocks' footprints are drawn every few frames, fading from light (start) to dark (end),
their centre paths as lines, the start (circle) and end (square) marked, the annotation span's
frames drawn thicker than the margins, and the table extent as the frame of the plot.
"""

from __future__ import annotations

import math
import os

import numpy as np

from lfo.core.demonstration import Demonstration
from lfo.utils import atomic

COLOURS = ("tab:blue", "tab:orange")


def footprint(pose: np.ndarray, size: float) -> np.ndarray:
    """(4, 2) corners of the square footprint of ``pose`` = (x, y, theta)."""
    c, s = math.cos(pose[2]), math.sin(pose[2])
    half = size / 2
    local = np.array([[-half, -half], [half, -half], [half, half], [-half, half]])
    return local @ np.array([[c, s], [-s, c]]) + pose[:2]


def plot_demo(demo: Demonstration, path: str | os.PathLike, every: int = 5, title: str | None = None) -> None:
    """Write a PNG of ``demo`` seen from above (atomically).

    Args:
        demo: a captured or performed demonstration.
        path: the PNG to write.
        every: draw a footprint every ``every`` frames (plus the first and last).
        title: plot title (default: session, annotation and sentence).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon, Rectangle

    poses = demo.poses()
    T = len(poses)
    src = demo.source or {}
    span = src.get("span")
    f0 = src.get("frame0", 0)
    names = demo.names or ["block 0", "block 1"]
    fig, ax = plt.subplots(figsize=(6, 6))
    xmin, ymin, xmax, ymax = demo.table
    ax.add_patch(Rectangle((xmin, ymin), xmax - xmin, ymax - ymin, fill=False, lw=2, ec="0.3"))
    idx = sorted(set(range(0, T, max(1, every))) | {T - 1})
    for b in range(poses.shape[1]):
        col = COLOURS[b % len(COLOURS)]
        for t in idx:
            alpha = 0.15 + 0.6 * t / max(T - 1, 1)
            corners = footprint(poses[t, b], demo.block_size)
            ax.add_patch(Polygon(corners, closed=True, fill=False, ec=col, alpha=alpha, lw=0.8))
        ax.plot(poses[:, b, 0], poses[:, b, 1], color=col, lw=0.8, alpha=0.6)
        if span:
            a, e = max(span[0] - f0, 0), min(span[1] - f0, T - 1)
            ax.plot(poses[a:e + 1, b, 0], poses[a:e + 1, b, 1], color=col, lw=2.2)
        role = "moving" if b == demo.moving else "static"
        ax.plot(*poses[0, b, :2], "o", color=col, ms=8, label=f"{names[b]} ({role}) start")
        ax.plot(*poses[-1, b, :2], "s", color=col, ms=8, mfc="none", mew=2, label=f"{names[b]} end")
    ax.set_xlim(xmin - 0.05, xmax + 0.05)
    ax.set_ylim(ymin - 0.05, ymax + 0.05)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m, table frame)")
    ax.set_ylabel("y (m)")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=7)
    if title is None:
        title = f"{src.get('session', '')} {src.get('annotation', '')}: {demo.sentence or demo.action or ''}"
    ax.set_title(title, fontsize=9)
    with atomic.atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=90, format="png")
    plt.close(fig)
