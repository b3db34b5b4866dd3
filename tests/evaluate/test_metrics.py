import numpy as np
import pytest

from lfo.evaluate import metrics


def test_rank_correlations():
    assert metrics.spearman([1, 2, 3, 4], [10, 20, 30, 40]) == pytest.approx(1.0)
    assert metrics.spearman([1, 2, 3, 4], [4, 3, 2, 1]) == pytest.approx(-1.0)
    assert np.isnan(metrics.spearman([1, 1, 1], [1, 2, 3]))
    assert metrics.kendall([1, 2, 3], [1, 3, 2]) == pytest.approx(1 / 3)
    assert metrics.pearson([0, 1, 2], [0, 2, 4]) == pytest.approx(1.0)


def test_voc_rewards_monotone_progress():
    assert metrics.voc(np.linspace(0, 1, 20)) == pytest.approx(1.0)
    assert metrics.voc(np.linspace(1, 0, 20)) == pytest.approx(-1.0)


def test_auc():
    assert metrics.auc([0.9, 0.8], [0.1, 0.2]) == 1.0
    assert metrics.auc([0.1], [0.9]) == 0.0
    assert metrics.auc([0.5, 0.5], [0.5]) == 0.5
    rng = np.random.default_rng(0)
    pos, neg = rng.normal(1, 1, 300), rng.normal(0, 1, 300)
    brute = np.mean([(p > n) + 0.5 * (p == n) for p in pos for n in neg])
    assert metrics.auc(pos, neg) == pytest.approx(brute)


def test_kappas():
    a = [0, 1, 1, 0, 1, 0]
    assert metrics.cohen_kappa(a, a) == pytest.approx(1.0)
    assert metrics.cohen_kappa([0, 1, 0, 1], [1, 0, 1, 0]) == pytest.approx(-1.0)
    # Fleiss' classic example (Wikipedia, 10 items x 5 categories, 14 raters): kappa = 0.210
    counts = np.array([[0, 0, 0, 0, 14], [0, 2, 6, 4, 2], [0, 0, 3, 5, 6], [0, 3, 9, 2, 0], [2, 2, 8, 1, 1],
                       [7, 7, 0, 0, 0], [3, 2, 6, 3, 0], [2, 5, 3, 2, 2], [6, 5, 2, 1, 0], [0, 2, 2, 3, 7]])
    assert metrics.fleiss_kappa(counts) == pytest.approx(0.210, abs=1e-3)
    # items with different numbers of raters use their own n_i: P_i = 1/3 and 0, P_e = 0.4^2 + 0.6^2
    assert metrics.fleiss_kappa(np.array([[1, 2], [1, 1]])) == pytest.approx((1 / 6 - 0.52) / 0.48)
    assert metrics.fleiss_kappa(np.array([[3, 0], [2, 0]])) is None  # chance agreement 1: undefined


def test_summary_and_disparity():
    s = metrics.summary([1.0, 2.0, 3.0])
    assert s["median"] == 2.0 and s["n"] == 3
    assert metrics.mean_abs_diff([1, 5], [2, 3]) == 1.5
