"""Held-out metrics of progress models and the classifier (plain numpy/scipy, no sklearn).

- ``spearman``: rank correlation of predicted progress with the true ramp over one
  demonstration's frames (ties in the ramp's flat parts get average ranks).
- ``roc_auc``: probability that a random positive scores above a random negative (ties
  count half) -- the Mann-Whitney U statistic, normalised.
"""

from __future__ import annotations

import numpy as np
from scipy.stats import rankdata, spearmanr


def spearman(pred: np.ndarray, true: np.ndarray, undefined: float = 0.0) -> float:
    """Spearman rho; ``undefined`` (0: no order to agree with) where either side is constant
    or has fewer than 2 values."""
    pred, true = np.asarray(pred, float), np.asarray(true, float)
    if len(pred) < 2 or np.ptp(pred) == 0 or np.ptp(true) == 0:
        return float(undefined)
    return float(spearmanr(pred, true).statistic)


def roc_auc(pos: np.ndarray, neg: np.ndarray) -> float:
    """ROC AUC of scores ``pos`` (should be high) vs ``neg``; NaN if either is empty."""
    pos, neg = np.asarray(pos, float).ravel(), np.asarray(neg, float).ravel()
    if len(pos) == 0 or len(neg) == 0:
        return float("nan")
    ranks = rankdata(np.concatenate([pos, neg]))
    u = ranks[: len(pos)].sum() - len(pos) * (len(pos) + 1) / 2
    return float(u / (len(pos) * len(neg)))
