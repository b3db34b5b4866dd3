"""Figures of the models stage: learning curves, predicted vs true progress, confusion matrix,
mean-final-progress matrix. PNGs written atomically (matplotlib, no display)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from lfo.core.actions import ACTIONS
from lfo.core.demonstration import Demonstration
from lfo.models.datasets import ramp, span_frames
from lfo.models.progress import ProgressModel
from lfo.utils.atomic import atomic_path


def _fig(rows=1, cols=1, size=(6, 4)):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(rows, cols, figsize=size)
    return plt, fig, ax


def _save(plt, fig, path: Path) -> str:
    fig.tight_layout()
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)
    return path.name


def learning_curves(path: Path, histories: dict) -> str:
    plt, fig, ax = _fig(size=(7, 4))
    for name, h in histories.items():
        line, = ax.plot(np.arange(1, len(h["train_loss"]) + 1), h["train_loss"], label=f"{name} train")
        ax.plot(np.arange(1, len(h["val_loss"]) + 1), h["val_loss"], "--", color=line.get_color(), label=f"{name} val")
    ax.set_xlabel("epoch")
    ax.set_ylabel("loss")
    ax.set_yscale("log")
    ax.legend(fontsize=6, ncol=2)
    ax.set_title("learning curves (val = held-back training demos)")
    return _save(plt, fig, path)


def predicted_vs_true(path: Path, model: ProgressModel, test: list[Demonstration]) -> str:
    own = [d for d in test if d.action == model.action]
    plt, fig, ax = _fig(1, 2, size=(10, 4))
    for d, p in zip(own, model.progress(own)):
        t = ramp(len(p), *span_frames(d, len(p)))
        ax[0].plot(np.arange(len(p)) / d.fps, p, lw=1)
        ax[0].plot(np.arange(len(p)) / d.fps, t, "k:", lw=0.6)
        ax[1].plot(t, p, ".", ms=2)
    ax[0].set_xlabel("time (s)")
    ax[0].set_ylabel("progress")
    ax[0].set_title(f"{model.action}: held-out demos (dotted = true ramp)")
    ax[1].plot([0, 1], [0, 1], "k--", lw=0.8)
    ax[1].set_xlabel("true ramp")
    ax[1].set_ylabel("predicted")
    ax[1].set_title("predicted vs true, every frame")
    return _save(plt, fig, path)


def matrix(path: Path, values, rows, cols, title: str, fmt: str = "{:.2f}", xlabel="", ylabel="") -> str:
    values = np.asarray(values, float)
    plt, fig, ax = _fig(size=(1.2 + 0.9 * len(cols), 1.0 + 0.6 * len(rows)))
    ax.imshow(values, cmap="viridis", vmin=0, vmax=max(1.0, float(values.max()) if values.size else 1.0))
    ax.set_xticks(range(len(cols)), cols, rotation=30)
    ax.set_yticks(range(len(rows)), rows)
    for i in range(len(rows)):
        for j in range(len(cols)):
            v = values[i, j]
            ax.text(j, i, fmt.format(v), ha="center", va="center", color="w" if v < 0.6 * max(values.max(), 1) else "k", fontsize=8)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    return _save(plt, fig, path)


def write_all(folder: Path, metrics: dict, model: ProgressModel, test: list[Demonstration]) -> list[str]:
    """Every figure of the stage into ``folder``; returns the file names."""
    folder = Path(folder)
    out = [learning_curves(folder / "learning_curves.png", metrics["histories"]),
           predicted_vs_true(folder / "progress_heldout.png", model, test)]
    c = metrics["classifier"]
    conf = np.asarray(c["confusion"])[: len(ACTIONS)]  # no held-out demo is truly "none"
    out.append(matrix(folder / "confusion.png", conf, list(ACTIONS), c["classes"], f"classifier confusion (held-out), accuracy {c['accuracy']:.2f}", "{:.0f}",
                      "predicted", "true"))
    pm = metrics["progress_matrix"]
    out.append(matrix(folder / "final_progress_matrix.png", pm["mean_final_progress"], pm["rows"], pm["columns"],
                      "mean final progress (held-out)", xlabel="progress model", ylabel="true action"))
    return out
