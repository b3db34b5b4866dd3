"""Ranking figures against independent values: hand-worked cases and scipy's own bootstrap."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from lfo.evaluate import grades


def test_the_bootstrap_interval_agrees_with_scipys():
    rng = np.random.default_rng(3)
    x = rng.random(40)
    y = x + rng.normal(0, 0.4, 40)
    lo, hi = grades.spearman_ci(x, y, seed=1)
    ref = stats.bootstrap((x, y), lambda a, b: stats.spearmanr(a, b).statistic, paired=True, vectorized=False,
                          method="percentile", n_resamples=2000, random_state=2).confidence_interval
    assert lo == pytest.approx(ref.low, abs=0.06) and hi == pytest.approx(ref.high, abs=0.06)
    rho = stats.spearmanr(x, y).statistic
    assert lo < rho < hi and grades.spearman_ci(x, y, seed=1) == (lo, hi)  # seeded: the same interval


def test_the_interval_is_undefined_where_rho_is():
    assert all(math.isnan(v) for v in grades.spearman_ci([1, 2, 3], [1, 2, 3]))  # too few
    assert all(math.isnan(v) for v in grades.spearman_ci([0.5] * 6, [1, 2, 3, 4, 5, 6]))  # constant side


def test_the_success_failure_gap_by_hand():
    # graded >= 7: progress 0.9, 0.7 (mean 0.8); graded <= 3: 0.2, 0.4 (mean 0.3); the 5 is neither
    assert grades.gap([0.9, 0.7, 0.5, 0.2, 0.4], [7, 10, 5, 3, 0]) == pytest.approx(0.5)
    assert grades.gap([0.9, 0.7], [8, 9]) != grades.gap([0.9, 0.7], [8, 9])  # no failures: NaN


def test_the_rater_ceiling_by_hand():
    # r1 and r2 order three demonstrations the same way (rho 1); r3 grades only two: left out of its pairs
    by_demo = [{"r1": 1, "r2": 2, "r3": 5}, {"r1": 5, "r2": 6}, {"r1": 9, "r2": 7, "r3": 1}]
    assert grades.rater_ceiling(by_demo) == pytest.approx(1.0)
    by_demo = [{"r1": 1, "r2": 9}, {"r1": 5, "r2": 5}, {"r1": 9, "r2": 1}]
    assert grades.rater_ceiling(by_demo) == pytest.approx(-1.0)


def test_the_table_has_every_action_and_pooled():
    rows = [{"action": a, "progress": p, "mean": m, "grades": {"r1": m, "r2": m}}
            for a, ps in (("closer", [0.1, 0.5, 0.9, 0.7]), ("away", [0.2, 0.3, 0.8, 0.6]))
            for p, m in zip(ps, [1, 4, 9, 6])]
    t = grades.table(rows)
    assert list(t) == ["away", "closer", "pooled"] and t["pooled"]["n"] == 8
    assert t["closer"]["spearman"] == pytest.approx(1.0) and t["closer"]["kendall"] == pytest.approx(1.0)
    assert t["pooled"]["raters"] == pytest.approx(1.0)
    assert "| pooled | 8 |" in grades.markdown(t)


class _FinalIsShare:
    """A progress model whose final progress is a fixed function of the demonstration (its mover's
    end x), so the expected figures are known in advance."""

    def __init__(self, sign: float):
        self.sign = sign

    def final_progress(self, demos):
        return np.array([self.sign * float(d.poses()[-1, d.moving, 0]) for d in demos])


def test_versus_ratings_ranks_each_models_action_against_its_mean_grades(tmp_path):
    import json

    from lfo.core.ratings import load_ratings

    entries = []
    for i, g in enumerate([1, 3, 5, 7, 9]):  # the further right the mover ends, the better the grade
        start = [[-0.2, 0.0, 0.0], [0.2, 0.1, 0.0]]
        entries.append({"id": f"d{i}", "action": "closer", "grades": [{"rater": "r1", "grade": g}, {"rater": "r2", "grade": g}],
                        "trajectory": {"format": "lfo.trajectory/1", "action": "closer", "moving": 0,
                                       "table": [-0.6, -0.4, 0.6, 0.4], "block_size": 0.0762, "start": start,
                                       "steps": [{"object": 0, "to": [-0.15 + 0.05 * i, 0.0, 0.0]}]}})
    path = tmp_path / "ratings.json"
    path.write_text(json.dumps({"format": "lfo.ratings/1", "scale": [0, 10], "ratings": entries}))
    ratings = load_ratings(path)
    same = grades.versus_ratings({"closer": _FinalIsShare(1.0), "away": _FinalIsShare(1.0)}, ratings)
    assert list(same) == ["closer"]  # no ratings of away: no row
    assert same["closer"]["spearman"] == pytest.approx(1.0) and same["closer"]["n"] == 5
    assert same["closer"]["raters"] == pytest.approx(1.0)
    backwards = grades.versus_ratings({"closer": _FinalIsShare(-1.0)}, ratings)
    assert backwards["closer"]["spearman"] == pytest.approx(-1.0) and backwards["closer"]["gap"] < 0


def test_the_report_shows_the_grades_table_with_the_raters_ceiling():
    from lfo.evaluate.report import grades_section

    rows = [{"action": "around", "progress": p, "mean": m, "grades": {"r1": m, "r2": 10 - m}}
            for p, m in zip([0.1, 0.4, 0.5, 0.9, 0.95], [1, 3, 6, 8, 9])]
    lines = grades_section({"ratings": "ratings.json", "around": grades.table(rows)["around"]})
    text = "\n".join(lines)
    assert "people's grades" in text and "`ratings.json`" in text
    assert "| around | 5 | 1.00 (" in text and "| -1.00 |" in text  # rho 1; the two raters disagree fully
    assert grades_section({"ratings": "ratings.json"}) == []  # no rated action: no section
