"""The generalisation table's figures: fractions, AUCs and merges against values worked out by hand."""

from __future__ import annotations

import numpy as np
import pytest

from lfo.evaluate import generalisation as gen
from lfo.evaluate.rules import RuleProgress, evaluate
from tests.helpers.handmade import make_demos


def test_figures_match_a_direct_computation_with_a_real_progress_function():
    demos = make_demos(4, seed=5)
    models = {a: RuleProgress(a) for a in ("closer", "past")}
    row = gen.figures(models, None, demos)
    assert row["n"] == 20 and row["classifier"] is None
    for a, m in models.items():
        own = np.array([m.final_progress([d])[0] for d in demos if d.action == a])
        other = np.array([m.final_progress([d])[0] for d in demos if d.action != a])
        assert row["actions"][a]["final_ge_0.8"] == pytest.approx(np.mean(own >= 0.8))
        by_hand = np.mean([(o > x) + 0.5 * (o == x) for o in own for x in other])
        assert row["actions"][a]["auc_other"] == pytest.approx(by_hand)
        assert row["actions"][a]["n_own"] == 4 and row["actions"][a]["n_other"] == 16
        performs = np.array([evaluate(d, a) >= 1 for d in demos if d.action != a])
        assert row["actions"][a]["n_other_performing"] == performs.sum()
        rest = other[~performs]
        assert row["actions"][a]["auc_other_rule"] == pytest.approx(
            np.mean([(o > x) + 0.5 * (o == x) for o in own for x in rest]))


def test_merge_weights_by_counts():
    a = {"n": 10, "actions": {"closer": {"n_own": 2, "n_other": 8, "final_ge_0.8": 0.5, "auc_other": 1.0}},
         "classifier": {"n": 10, "accuracy": 0.9, "errors": {"closer->next_to": 1}}}
    b = {"n": 20, "actions": {"closer": {"n_own": 6, "n_other": 14, "final_ge_0.8": 1.0, "auc_other": 0.6}},
         "classifier": {"n": 20, "accuracy": 0.6, "errors": {"closer->next_to": 3, "away->past": 5}}}
    m = gen.merge([a, b])
    assert m["actions"]["closer"]["final_ge_0.8"] == pytest.approx((0.5 * 2 + 1.0 * 6) / 8)
    assert m["actions"]["closer"]["auc_other"] == pytest.approx((1.0 * 2 + 0.6 * 6) / 8)
    assert m["classifier"]["accuracy"] == pytest.approx((9 + 12) / 30)
    assert m["classifier"]["errors"] == {"away->past": 5, "closer->next_to": 4}


def test_table_marks_figures_under_their_targets_and_missing_sets():
    row = {"n": 3, "actions": {"away": {"n_own": 3, "n_other": 0, "final_ge_0.8": 0.79, "auc_other": None}},
           "classifier": {"n": 3, "accuracy": 0.9, "errors": {}}}
    md = gen.table({"in-performer": row, "cross-recording": "no 15-class recordings"})
    assert "| in-performer | 3 | 0.79* / — (3) | 0.90 / 0.90 (3) |" in md
    assert "| cross-recording | — | — | no 15-class recordings |" in md


class NamesOneAction:
    """A classifier that names every take ``action`` (the accounting under test, not a model)."""

    classes = ["none", "closer", "away", "next_to", "past", "around"]

    def __init__(self, action):
        self.k = self.classes.index(action)

    def predict_proba(self, demos):
        p = np.zeros((len(demos), len(self.classes)))
        p[:, self.k] = 1.0
        return p


def test_rule_consistent_accuracy_counts_actions_the_take_also_performs():
    """Every take named "closer": strictly right only on closer takes; rule-consistent also on the
    takes that closer's own rule grades 1 (the next-to takes end closer too)."""
    from lfo.evaluate.rules import evaluate

    demos = make_demos(3, seed=2)
    row = gen.figures({}, NamesOneAction("closer"), demos)
    assert row["classifier"]["accuracy"] == pytest.approx(np.mean([d.action == "closer" for d in demos]))
    by_rule = np.mean([d.action == "closer" or evaluate(d, "closer") >= 1 for d in demos])
    assert row["classifier"]["rule_consistent"] == pytest.approx(by_rule)
    assert row["classifier"]["rule_consistent"] > row["classifier"]["accuracy"]  # next-to takes count


def test_session_folds_pair_every_session_with_another():
    demos = make_demos(2, seed=1, actions=("closer",))
    demos[0].source["session"], demos[1].source["session"] = "S1", "S3"
    assert gen.session_folds(demos, "closer") == [("S1", "S3"), ("S3", "S1")]
    assert gen.session_folds(demos, "away") == []


def test_final_on_the_takes_graded_1_counts_only_those_and_merges_by_their_count():
    demos = make_demos(4, seed=5)
    model = RuleProgress("away")
    row = gen.figures({"away": model}, None, demos)["actions"]["away"]
    own = [d for d in demos if d.action == "away"]
    graded_1 = [d for d in own if evaluate(d, "away") >= 1]
    assert row["n_own_rule_1"] == len(graded_1)
    if graded_1:
        assert row["final_ge_0.8_rule_1"] == pytest.approx(np.mean(model.final_progress(graded_1) >= 0.8))
    a = {"n": 4, "actions": {"away": {"n_own": 4, "n_other": 0, "final_ge_0.8": 0.5, "auc_other": None,
                                      "n_own_rule_1": 2, "final_ge_0.8_rule_1": 1.0}}, "classifier": None}
    b = {"n": 6, "actions": {"away": {"n_own": 6, "n_other": 0, "final_ge_0.8": 0.5, "auc_other": None,
                                      "n_own_rule_1": 6, "final_ge_0.8_rule_1": 0.5}}, "classifier": None}
    m = gen.merge([a, b])["actions"]["away"]
    assert m["n_own_rule_1"] == 8 and m["final_ge_0.8_rule_1"] == pytest.approx((2 * 1.0 + 6 * 0.5) / 8)
    md = gen.table({"in-performer": gen.merge([a, b])})
    assert "- in-performer: away 0.62 (8)" in md
