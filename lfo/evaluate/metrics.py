"""Machine comparisons the dissertation's evaluation asks for (scipy where it has them).

Progress against grades (Spearman, Kendall, Pearson), progress against time within a
demonstration (value-order correlation, VOC), separating positives from negatives (ROC AUC),
agreement between raters (Cohen's and Fleiss' kappa, mean absolute difference).

One convention for every correlation here: NaN where it is undefined (fewer than two values,
or a side that never changes); callers that want another reading say so where they call.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np
from scipy import stats


def _defined(a: np.ndarray, b: np.ndarray) -> bool:
    return len(a) >= 2 and len(a) == len(b) and np.ptp(a) > 0 and np.ptp(b) > 0


def spearman(a: Sequence[float], b: Sequence[float]) -> float:
    """Spearman rank correlation, ties at average ranks (NaN when either side is constant or
    fewer than 2 values)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if not _defined(a, b):
        return float("nan")
    return float(stats.spearmanr(a, b).statistic)


def kendall(a: Sequence[float], b: Sequence[float]) -> float:
    """Kendall's tau-b (NaN when undefined)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if not _defined(a, b):
        return float("nan")
    return float(stats.kendalltau(a, b).statistic)


def pearson(a: Sequence[float], b: Sequence[float]) -> float:
    """Pearson correlation (NaN when undefined)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if not _defined(a, b):
        return float("nan")
    return float(stats.pearsonr(a, b).statistic)


def voc(progress: Sequence[float]) -> float:
    """Value-order correlation: Spearman between a progress curve and frame order (1 = monotone rise)."""
    p = np.asarray(progress, float)
    return spearman(p, np.arange(len(p)))


def auc(positives: Sequence[float], negatives: Sequence[float]) -> float:
    """ROC AUC: probability a positive scores above a negative (ties count half; the Mann-Whitney U
    statistic, normalised); NaN if either side is empty."""
    pos, neg = np.asarray(positives, float).ravel(), np.asarray(negatives, float).ravel()
    if len(pos) == 0 or len(neg) == 0:
        return float("nan")
    ranks = stats.rankdata(np.concatenate([pos, neg]))
    u = ranks[: len(pos)].sum() - len(pos) * (len(pos) + 1) / 2
    return float(u / (len(pos) * len(neg)))


def cohen_kappa(a: Sequence, b: Sequence) -> float:
    """Cohen's kappa between two raters' labels."""
    a, b = np.asarray(a), np.asarray(b)
    cats = np.union1d(a, b)
    po = float(np.mean(a == b))
    pe = float(sum(np.mean(a == c) * np.mean(b == c) for c in cats))
    return float("nan") if pe == 1 else (po - pe) / (1 - pe)


def fleiss_kappa(counts: np.ndarray | Sequence[Sequence[int]]) -> float | None:
    """Fleiss' kappa from an (items x categories) table of how many raters chose each category.

    Items may have different numbers of raters (each item's agreement uses its own n_i; items
    with fewer than two raters are left out); with equal n this is Fleiss (1971) exactly.
    None when fewer than one item has two raters or chance agreement is 1.
    """
    counts = np.asarray(counts, dtype=float)
    if counts.ndim != 2:
        raise ValueError(f"counts must be items x categories, got shape {counts.shape}")
    n_i = counts.sum(axis=1)
    counts, n_i = counts[n_i >= 2], n_i[n_i >= 2]
    if len(counts) == 0:
        return None
    p_i = ((counts ** 2).sum(axis=1) - n_i) / (n_i * (n_i - 1))
    p_bar = p_i.mean()
    p_j = counts.sum(axis=0) / n_i.sum()
    p_e = float((p_j ** 2).sum())
    if math.isclose(p_e, 1.0):
        return None
    return float((p_bar - p_e) / (1 - p_e))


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
