"""Machine comparisons the dissertation's evaluation asks for (scipy where it has them).

Progress against grades (Spearman, Kendall, Pearson), progress against time within a
demonstration (value-order correlation, VOC), separating positives from negatives (ROC AUC),
agreement between raters (Cohen's and Fleiss' kappa, mean absolute difference).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
from scipy import stats

from lfo.evaluate import agreement
from lfo.models import metrics as models_metrics


def spearman(a: Sequence[float], b: Sequence[float]) -> float:
    """Spearman rank correlation (NaN when either side is constant or fewer than 2 values)."""
    return models_metrics.spearman(a, b, undefined=float("nan"))


def kendall(a: Sequence[float], b: Sequence[float]) -> float:
    """Kendall's tau-b (NaN when undefined)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if len(a) < 2 or np.ptp(a) == 0 or np.ptp(b) == 0:
        return float("nan")
    return float(stats.kendalltau(a, b).statistic)


def pearson(a: Sequence[float], b: Sequence[float]) -> float:
    """Pearson correlation (NaN when undefined)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if len(a) < 2 or np.ptp(a) == 0 or np.ptp(b) == 0:
        return float("nan")
    return float(stats.pearsonr(a, b).statistic)


def voc(progress: Sequence[float]) -> float:
    """Value-order correlation: Spearman between a progress curve and frame order (1 = monotone rise)."""
    p = np.asarray(progress, float)
    return spearman(p, np.arange(len(p)))


def auc(positives: Sequence[float], negatives: Sequence[float]) -> float:
    """ROC AUC: probability a positive scores above a negative (ties count half; Mann-Whitney U)."""
    return models_metrics.roc_auc(positives, negatives)


def cohen_kappa(a: Sequence, b: Sequence) -> float:
    """Cohen's kappa between two raters' labels."""
    a, b = np.asarray(a), np.asarray(b)
    cats = np.union1d(a, b)
    po = float(np.mean(a == b))
    pe = float(sum(np.mean(a == c) * np.mean(b == c) for c in cats))
    return float("nan") if pe == 1 else (po - pe) / (1 - pe)


def fleiss_kappa(counts: np.ndarray) -> float:
    """Fleiss' kappa from ``counts`` (items x categories): how many raters put each item in each category.

    Every item must have the same number of raters.
    """
    counts = np.asarray(counts, float)
    n = counts.sum(1)
    if len(counts) == 0 or np.any(n != n[0]) or n[0] < 2:
        raise ValueError("fleiss_kappa: every item needs the same number (>= 2) of ratings")
    kappa = agreement.fleiss_kappa(counts)
    return float("nan") if kappa is None else kappa


def mean_abs_diff(a: Sequence[float], b: Sequence[float]) -> float:
    """Mean absolute difference (the original's "rater disparity")."""
    return float(np.mean(np.abs(np.asarray(a, float) - np.asarray(b, float))))


def summary(values: Sequence[float]) -> dict:
    """Mean, median, standard deviation, min, max and count of a sample."""
    v = np.asarray(values, float)
    if len(v) == 0:
        return {"n": 0}
    return {"n": int(len(v)), "mean": float(v.mean()), "median": float(np.median(v)), "std": float(v.std()),
            "min": float(v.min()), "max": float(v.max())}
