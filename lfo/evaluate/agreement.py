"""Statistics of human ratings: mean grade and rater disparity, confusion and accuracy, A/B
preference with a Wilson interval, and rank correlation with automatic scores (Fleiss' kappa and
the correlations themselves are in :mod:`lfo.evaluate.metrics`).

Plain functions over plain data (lists, dicts, arrays), so the review app, reports and tests
share one implementation. The dissertation's numbers these reproduce are in
``../shared/docs/reference.md`` (rater disparity = mean absolute difference between raters of
the same clip; Fleiss' kappa over the which-sentence answers).
"""

from __future__ import annotations

import itertools
import math
from collections import defaultdict
from typing import Hashable, Iterable, Mapping, Sequence

import numpy as np

from lfo.evaluate import metrics


def rater_disparity(by_clip: Mapping[Hashable, Mapping[Hashable, float]]) -> float | None:
    """Mean absolute difference between raters of the same clip.

    Per clip rated by two or more raters: the mean |g_i - g_j| over rater pairs; then the mean
    over those clips (with two raters per clip this is the mean of |g_1 - g_2|). None if no clip
    has two raters.
    """
    per_clip = []
    for grades in by_clip.values():
        values = list(grades.values())
        if len(values) >= 2:
            per_clip.append(np.mean([abs(a - b) for a, b in itertools.combinations(values, 2)]))
    return float(np.mean(per_clip)) if per_clip else None


def grade_summary(rows: Iterable[Mapping], keys: Sequence[str] = ("action", "agent", "model_version")) -> list[dict]:
    """Mean grade and rater disparity per group (default action x agent x model version).

    Args:
        rows: one per grade, with ``clip``, ``rater``, ``grade`` and the ``keys``.
        keys: the grouping columns.

    Returns:
        One dict per group, sorted: the keys, ``n_clips``, ``n_grades``, ``n_raters``,
        ``mean_grade`` (over all grades), ``sd_grade`` and ``disparity`` (None if no clip has two raters).
    """
    groups: dict[tuple, dict] = defaultdict(lambda: defaultdict(dict))
    for r in rows:
        groups[tuple(r.get(k) for k in keys)][r["clip"]][r["rater"]] = float(r["grade"])
    out = []
    for key in sorted(groups, key=lambda k: tuple("" if v is None else str(v) for v in k)):
        by_clip = groups[key]
        grades = [g for clip in by_clip.values() for g in clip.values()]
        raters = {rater for clip in by_clip.values() for rater in clip}
        out.append({**dict(zip(keys, key)), "n_clips": len(by_clip), "n_grades": len(grades),
                    "n_raters": len(raters), "mean_grade": float(np.mean(grades)),
                    "sd_grade": float(np.std(grades, ddof=1)) if len(grades) > 1 else None,
                    "disparity": rater_disparity(by_clip)})
    return out


def confusion_matrix(truth: Sequence[Hashable], answers: Sequence[Hashable], true_labels: Sequence[Hashable],
                     answer_labels: Sequence[Hashable] | None = None) -> np.ndarray:
    """Counts: row = true label, column = answered label (answers outside the labels raise)."""
    answer_labels = list(true_labels if answer_labels is None else answer_labels)
    rows = {k: i for i, k in enumerate(true_labels)}
    cols = {k: i for i, k in enumerate(answer_labels)}
    m = np.zeros((len(rows), len(cols)), dtype=int)
    for t, a in zip(truth, answers, strict=True):
        if t not in rows or a not in cols:
            raise ValueError(f"label {t!r} -> {a!r} not among {list(rows)} x {list(cols)}")
        m[rows[t], cols[a]] += 1
    return m


def accuracy(truth: Sequence[Hashable], answers: Sequence[Hashable], ignore: Iterable[Hashable] = ()) -> float | None:
    """Share of answers equal to the truth, leaving out answers in ``ignore`` (None if none left)."""
    ignore = set(ignore)
    pairs = [(t, a) for t, a in zip(truth, answers, strict=True) if a not in ignore]
    return float(np.mean([t == a for t, a in pairs])) if pairs else None


def wilson_interval(successes: int, n: int, confidence: float = 0.95) -> tuple[float, float] | None:
    """Wilson score interval for a proportion (sensible at small n and near 0 or 1); None if n == 0."""
    if n <= 0:
        return None
    if not 0 <= successes <= n:
        raise ValueError(f"successes {successes} not in 0..{n}")
    from scipy import stats  # imported when used: it costs a second at start-up

    z = float(stats.norm.ppf(0.5 + confidence / 2))
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return max(0.0, centre - half), min(1.0, centre + half)


def preference(wins: int, n: int, confidence: float = 0.95) -> dict:
    """A/B preference: share of ``n`` comparisons won, with its Wilson interval."""
    return {"n": int(n), "wins": int(wins), "share": (wins / n) if n else None,
            "ci": list(wilson_interval(wins, n, confidence)) if n else None, "confidence": confidence}


def correlation(x: Sequence[float | None], y: Sequence[float | None]) -> dict:
    """Spearman's rho (:func:`lfo.evaluate.metrics.spearman`) and its p-value over the pairs where
    both values are known.

    Returns {"rho", "p", "n"}; rho and p are None with fewer than 3 pairs or a constant side.
    """
    pairs = [(float(a), float(b)) for a, b in zip(x, y, strict=True)
             if a is not None and b is not None and math.isfinite(a) and math.isfinite(b)]
    n = len(pairs)
    a, b = np.array(pairs).T if n else (np.zeros(0), np.zeros(0))
    rho = metrics.spearman(a, b) if n >= 3 else float("nan")
    if not math.isfinite(rho):
        return {"rho": None, "p": None, "n": n}
    from scipy import stats

    return {"rho": rho, "p": float(stats.spearmanr(a, b).pvalue), "n": n}


def inter_rater_spearman(by_clip: Mapping[Hashable, Mapping[Hashable, float]]) -> dict:
    """Mean over rater pairs of the Spearman correlation on the clips both graded (>= 3 shared)."""
    by_rater: dict[Hashable, dict] = defaultdict(dict)
    for clip, grades in by_clip.items():
        for rater, g in grades.items():
            by_rater[rater][clip] = g
    rhos = []
    for r1, r2 in itertools.combinations(sorted(by_rater, key=str), 2):
        shared = sorted(set(by_rater[r1]) & set(by_rater[r2]), key=str)
        res = correlation([by_rater[r1][c] for c in shared], [by_rater[r2][c] for c in shared])
        if res["rho"] is not None:
            rhos.append(res["rho"])
    return {"rho": float(np.mean(rhos)) if rhos else None, "pairs": len(rhos)}
