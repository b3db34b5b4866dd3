"""Rating statistics against values computed by hand (or published worked examples)."""

from __future__ import annotations

import math

import pytest

from lfo.evaluate import agreement, metrics


def test_rater_disparity_is_the_mean_absolute_difference_between_raters():
    by_clip = {"c1": {"a": 5, "b": 7}, "c2": {"a": 3, "b": 3}, "c3": {"a": 1, "b": 4, "c": 7}, "c4": {"a": 9}}
    # c1: 2; c2: 0; c3: (3 + 6 + 3) / 3 = 4; c4 has one rater and does not count
    assert agreement.rater_disparity(by_clip) == pytest.approx(2.0)
    assert agreement.rater_disparity({"c": {"a": 1}}) is None


def test_grade_summary_groups_by_action_agent_and_version():
    rows = [
        {"clip": "x1", "rater": "a", "grade": 6, "action": "around", "agent": "greedy", "model_version": "v1"},
        {"clip": "x1", "rater": "b", "grade": 2, "action": "around", "agent": "greedy", "model_version": "v1"},
        {"clip": "x2", "rater": "a", "grade": 7, "action": "around", "agent": "greedy", "model_version": "v1"},
        {"clip": "y1", "rater": "a", "grade": 9, "action": "around", "agent": "greedy", "model_version": "v2"},
        {"clip": "z1", "rater": "a", "grade": 4, "action": "past", "agent": "reinforce", "model_version": "v1"},
    ]
    out = agreement.grade_summary(rows)
    assert [(g["action"], g["agent"], g["model_version"]) for g in out] == [
        ("around", "greedy", "v1"), ("around", "greedy", "v2"), ("past", "reinforce", "v1")]
    g = out[0]
    assert (g["n_clips"], g["n_grades"], g["n_raters"]) == (2, 3, 2)
    assert g["mean_grade"] == pytest.approx(5.0)
    assert g["disparity"] == pytest.approx(4.0)
    assert g["sd_grade"] == pytest.approx(math.sqrt(((6 - 5) ** 2 + (2 - 5) ** 2 + (7 - 5) ** 2) / 2))
    assert out[1]["disparity"] is None and out[1]["mean_grade"] == 9


def test_confusion_matrix_and_accuracy():
    truth = ["closer", "closer", "away", "past", "past", "past"]
    answers = ["closer", "next_to", "past", "past", "none", "past"]
    labels = ["closer", "away", "next_to", "past", "around"]
    m = agreement.confusion_matrix(truth, answers, labels, labels + ["none"])
    assert m.shape == (5, 6) and m.sum() == 6
    assert m[0, 0] == 1 and m[0, 2] == 1 and m[1, 3] == 1 and m[3, 3] == 2 and m[3, 5] == 1
    assert agreement.accuracy(truth, answers) == pytest.approx(3 / 6)
    assert agreement.accuracy(truth, answers, ignore=("none",)) == pytest.approx(3 / 5)
    with pytest.raises(ValueError):
        agreement.confusion_matrix(["closer"], ["banana"], labels)


def test_fleiss_kappa_matches_the_worked_example():
    # Fleiss (1971) as worked on Wikipedia: 10 subjects, 14 raters, 5 categories -> kappa 0.210
    table = [[0, 0, 0, 0, 14], [0, 2, 6, 4, 2], [0, 0, 3, 5, 6], [0, 3, 9, 2, 0], [2, 2, 8, 1, 1],
             [7, 7, 0, 0, 0], [3, 2, 6, 3, 0], [2, 5, 3, 2, 2], [6, 5, 2, 1, 0], [0, 2, 2, 3, 7]]
    assert metrics.fleiss_kappa(table) == pytest.approx(0.2099, abs=5e-4)
    assert metrics.fleiss_kappa([[2, 0], [0, 2]]) == pytest.approx(1.0)   # perfect agreement
    assert metrics.fleiss_kappa([[1, 1], [1, 1]]) == pytest.approx(-1.0)  # P_i = 0, P_e = 1/2
    # items with a single rater are left out; all-one-category -> undefined
    assert metrics.fleiss_kappa([[2, 0], [0, 2], [1, 0]]) == pytest.approx(1.0)
    assert metrics.fleiss_kappa([[3, 0], [3, 0]]) is None


def test_wilson_interval_by_hand():
    lo, hi = agreement.wilson_interval(8, 10)
    z = 1.959964
    centre = (0.8 + z * z / 20) / (1 + z * z / 10)
    half = z * math.sqrt(0.8 * 0.2 / 10 + z * z / 400) / (1 + z * z / 10)
    assert (lo, hi) == pytest.approx((centre - half, centre + half), abs=1e-6)
    assert (lo, hi) == pytest.approx((0.4902, 0.9433), abs=1e-4)
    lo0, hi0 = agreement.wilson_interval(0, 10)
    assert lo0 == 0.0 and hi0 == pytest.approx(0.2775, abs=1e-4)
    assert agreement.wilson_interval(0, 0) is None
    p = agreement.preference(8, 10)
    assert p["share"] == 0.8 and p["ci"] == pytest.approx([lo, hi])


def test_spearman_by_hand_with_ties_and_missing_values():
    x = [1, 2, 3, 4, 5, None]
    y = [5, 6, 7, 8, 7, 3]
    # ranks of y: 1, 2, 3.5, 5, 3.5 -> rho = 8 / sqrt(10 * 9.5)
    res = agreement.correlation(x, y)
    assert res["n"] == 5 and res["rho"] == pytest.approx(8 / math.sqrt(95))
    assert agreement.correlation([1, 2], [2, 1])["rho"] is None
    assert agreement.correlation([1, 1, 1], [1, 2, 3])["rho"] is None


def test_inter_rater_spearman():
    by_clip = {f"c{i}": {"a": i, "b": 2 * i, "c": -i} for i in range(5)}
    res = agreement.inter_rater_spearman(by_clip)
    assert res["pairs"] == 3 and res["rho"] == pytest.approx((1 - 1 - 1) / 3)
