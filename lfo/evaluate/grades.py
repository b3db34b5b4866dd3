"""How well a progress function ranks performances the way people graded them.

Per action and pooled over actions: Spearman between final progress and mean grade with a
bootstrap 95 % interval (demonstrations resampled, seeded), Kendall's tau-b, and beside them
the ceiling the raters set themselves (Spearman between two raters over the demonstrations
both graded). Because a model that rates everything alike or rises monotonically can game
rank figures, the success-failure gap is reported too: mean final progress on demonstrations
graded >= 7 minus on those graded <= 3.
"""

from __future__ import annotations

from collections import defaultdict
from typing import Mapping, Sequence

import numpy as np
from scipy import stats

from lfo.evaluate.metrics import kendall, spearman

#: Mean grades at or above / at or below these are the successes / failures of the gap.
SUCCESS_AT, FAILURE_AT = 7.0, 3.0
BOOTSTRAP = 2000


def spearman_ci(progress: Sequence[float], grades: Sequence[float], seed: int = 0,
                n_resamples: int = BOOTSTRAP) -> tuple[float, float]:
    """Percentile bootstrap 95 % interval of Spearman's rho: the pairs resampled with replacement
    (seeded), each resample ranked with ties at average ranks (``scipy.stats.rankdata``);
    resamples where a side is constant are left out."""
    x, y = np.asarray(progress, float), np.asarray(grades, float)
    if len(x) < 4 or np.ptp(x) == 0 or np.ptp(y) == 0:
        return (float("nan"), float("nan"))
    idx = np.random.default_rng(seed).integers(0, len(x), size=(n_resamples, len(x)))
    rx, ry = stats.rankdata(x[idx], axis=1), stats.rankdata(y[idx], axis=1)
    rx, ry = rx - rx.mean(1, keepdims=True), ry - ry.mean(1, keepdims=True)
    den = np.sqrt((rx**2).sum(1) * (ry**2).sum(1))
    ok = den > 0
    rho = (rx[ok] * ry[ok]).sum(1) / den[ok]
    lo, hi = np.percentile(rho, [2.5, 97.5])
    return (float(lo), float(hi))


def gap(progress: Sequence[float], grades: Sequence[float]) -> float:
    """Mean progress where the grade is >= SUCCESS_AT minus where it is <= FAILURE_AT (NaN if a side is empty)."""
    p, g = np.asarray(progress, float), np.asarray(grades, float)
    hi, lo = p[g >= SUCCESS_AT], p[g <= FAILURE_AT]
    return float(hi.mean() - lo.mean()) if len(hi) and len(lo) else float("nan")


def agreement(progress: Sequence[float], grades: Sequence[float], seed: int = 0) -> dict:
    """n, Spearman (+ 95 % interval), Kendall's tau and the success-failure gap of one set."""
    lo, hi = spearman_ci(progress, grades, seed)
    return {"n": len(progress), "spearman": spearman(progress, grades), "ci95": [lo, hi],
            "kendall": kendall(progress, grades), "gap": gap(progress, grades)}


def rater_ceiling(grades_by_rater: Sequence[Mapping[str, float]]) -> float:
    """Mean Spearman over pairs of raters, each pair over the demonstrations both graded."""
    raters = sorted({r for gs in grades_by_rater for r in gs})
    rhos = []
    for i, a in enumerate(raters):
        for b in raters[i + 1:]:
            both = [(gs[a], gs[b]) for gs in grades_by_rater if a in gs and b in gs]
            if len(both) >= 3:
                rhos.append(spearman(*zip(*both)))
    rhos = [r for r in rhos if np.isfinite(r)]
    return float(np.mean(rhos)) if rhos else float("nan")


def table(rows: Sequence[Mapping], seed: int = 0) -> dict:
    """Per action and pooled figures from rows with ``action``, ``progress``, ``mean`` (the mean
    grade) and ``grades`` (rater -> grade)."""
    by: dict[str, list[Mapping]] = defaultdict(list)
    for r in rows:
        by[r["action"]].append(r)
    out = {}
    for name, rs in [*sorted(by.items()), ("pooled", list(rows))]:
        fig = agreement([r["progress"] for r in rs], [r["mean"] for r in rs], seed)
        fig["raters"] = rater_ceiling([r["grades"] for r in rs])
        out[name] = fig
    return out


def markdown(figures: Mapping[str, Mapping], title: str = "") -> str:
    """The table as markdown: one row per action, then pooled."""
    lines = ([f"**{title}**", ""] if title else []) + [
        "| | n | Spearman (95 % CI) | Kendall τ | gap ≥7 − ≤3 | raters' ρ |", "|---|---|---|---|---|---|"]
    for name, f in figures.items():
        lo, hi = f["ci95"]
        lines.append(f"| {name} | {f['n']} | {f['spearman']:.2f} ({lo:.2f} – {hi:.2f}) | {f['kendall']:.2f} | "
                     f"{f['gap']:.2f} | {f['raters']:.2f} |")
    return "\n".join(lines) + "\n"


def rating_rows(ratings, progress) -> list[dict]:
    """The rows :func:`table` takes, from ``lfo.ratings/1`` ratings and their final progress."""
    return [{"action": r.action, "progress": float(p), "mean": r.mean, "grades": dict(r.grades)}
            for r, p in zip(ratings, progress)]


def versus_ratings(models: Mapping[str, object], ratings, seed: int = 0) -> dict:
    """Each model's figures (:func:`table`'s row) on the rated demonstrations of its action, for
    the actions the ``lfo.ratings/1`` set ``ratings`` grades four times or more."""
    out = {}
    for action, model in models.items():
        mine = [r for r in ratings.ratings if r.action == action]
        if len(mine) >= 4:
            out[action] = table(rating_rows(mine, model.final_progress([r.demo for r in mine])), seed)[action]
    return out
