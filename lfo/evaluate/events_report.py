"""Figures of the event slot model's cross-validation: scores, the results table, confusion plots.

Whole-event accuracy (all five slots right) and per-slot accuracy, summarised over folds and
split seeds beside the published figures (Do and Pustejovsky, ESANN 2017).
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

from lfo.capture.ecat_learning import SLOTS
from lfo.evaluate.agreement import confusion_matrix
from lfo.models.events import WindowSet
from lfo.utils.atomic import atomic_path

#: The published figures (Do and Pustejovsky, ESANN 2017; ../shared/data/README.md).
PUBLISHED = [
    ("baseline (published)", "6%", "—"),
    ("quantitative LSTM (published)", "39%", "—"),
    ("quantitative LSTM-CRF (published)", "48%", "—"),
    ("qualitative LSTM-CRF (published)", "60%", "80–93%"),
]
DECODER_NAMES = {"crf": "CRF (joint, per window)", "crf_seq": "CRF + Viterbi over the session's windows",
                 "independent": "independent heads"}


def scores(pred: np.ndarray, true: np.ndarray) -> dict[str, float]:
    """Whole-event accuracy (all five slots right) and per-slot accuracy."""
    if len(true) == 0:
        return {"whole": float("nan"), **{s: float("nan") for s in SLOTS}}
    ok = pred == true
    return {"whole": float(ok.all(1).mean()), **{s: float(ok[:, i].mean()) for i, s in enumerate(SLOTS)}}


def summarise(runs: list[dict[str, float]]) -> dict:
    """Mean and spread over cross-validation runs of each score, with the runs."""
    keys = ["whole", *SLOTS]
    arr = np.array([[r[k] for k in keys] for r in runs])
    return {"mean": dict(zip(keys, arr.mean(0).tolist())), "std": dict(zip(keys, arr.std(0).tolist())),
            "runs": runs}


def majority_baseline(train: WindowSet, test: WindowSet) -> np.ndarray:
    """The baseline: every test window gets the label combination most common in training."""
    top = Counter(map(tuple, train.labels)).most_common(1)[0][0]
    return np.array([top] * len(test.labels), dtype=object).reshape(-1, 5)


def _pct(m: dict, s: dict, k: str) -> str:
    return f"{100 * m[k]:.1f} ± {100 * s[k]:.1f}"


def results_table(metrics: dict) -> str:
    """The markdown table: whole-event and per-slot accuracy, ours beside the published figures."""
    n = metrics["protocol"]
    lines = [f"Held-out sessions: {n['folds']}-fold cross-validation by session (stratified by class file), "
             f"{n['split_seeds']} split seed(s); mean ± std over {n['folds'] * n['split_seeds']} folds; "
             f"{n['sessions']} sessions, {n['windows']} windows.", "",
             "| model | features | decoder | whole event | " + " | ".join(SLOTS) + " |",
             "|---|---|---|---|" + "---|" * len(SLOTS)]
    for name, whole, slot in PUBLISHED:
        lines.append(f"| {name} | | | {whole} | " + " | ".join([slot] * len(SLOTS)) + " |")
    b = metrics["baseline_majority"]
    lines.append("| majority combination (ours) | — | — | " + " | ".join(_pct(b["mean"], b["std"], k) for k in
                                                                      ["whole", *SLOTS]) + " |")
    for key, r in metrics["configs"].items():
        fs, dec = key.split("/")
        best = " **(best)**" if key == metrics["best"] else ""
        lines.append(f"| slot encoder{best} | {fs} | {DECODER_NAMES[dec]} | "
                     + " | ".join(_pct(r["mean"], r["std"], k) for k in ["whole", *SLOTS]) + " |")
    return "\n".join(lines) + "\n"


def confusion_plots(out_dir: Path, true: np.ndarray, pred: np.ndarray) -> list[str]:
    """One ``confusion_<slot>.png`` per slot of the held-out predictions; their file names."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    files = []
    for i, slot in enumerate(SLOTS):
        labels = sorted(set(true[:, i]) | set(pred[:, i]))
        cm = confusion_matrix(true[:, i], pred[:, i], labels)
        fig, ax = plt.subplots(figsize=(1.2 + 0.8 * len(labels), 1.0 + 0.8 * len(labels)))
        ax.imshow(cm / np.maximum(cm.sum(1, keepdims=True), 1), cmap="Blues", vmin=0, vmax=1)
        for (r, c), v in np.ndenumerate(cm):
            ax.text(c, r, str(v), ha="center", va="center", fontsize=8)
        ax.set_xticks(range(len(labels)), labels, rotation=45, ha="right")
        ax.set_yticks(range(len(labels)), labels)
        ax.set_xlabel("predicted")
        ax.set_ylabel("true")
        ax.set_title(f"{slot} (held-out, acc {np.trace(cm) / max(cm.sum(), 1):.3f})")
        fig.tight_layout()
        path = out_dir / f"confusion_{slot}.png"
        with atomic_path(path) as tmp:
            fig.savefig(tmp, dpi=100)
        plt.close(fig)
        files.append(path.name)
    return files
