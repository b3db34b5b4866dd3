"""The rule gate on the classifier's posterior: hand-made probabilities, hand-made takes, a trained classifier."""

from __future__ import annotations

import numpy as np
import pytest

from lfo.core.actions import ACTIONS
from lfo.evaluate import generalisation as gen
from lfo.evaluate.rule_gate import gate, grades_by_action, posterior
from lfo.evaluate.rules import evaluate
from lfo.models.datasets import CLASSES
from tests.helpers.handmade import make_demos


def test_gate_drops_the_actions_graded_0_and_renormalises():
    proba = np.array([[0.1, 0.2, 0.3, 0.4, 0.0, 0.0], [0.5, 0.1, 0.1, 0.1, 0.1, 0.1], [0.0, 0.0, 0.2, 0.0, 0.0, 0.8]])
    classes = tuple(ACTIONS) + ("none",)
    grades = np.array([[1.0, 0.0, 0.5, 0.0, 0.0], [0.0] * 5, [0.0, 0.0, 0.0, 0.0, 0.0]])
    out = gate(proba, grades, classes)
    # row 0: only the first and third actions and "none" stay, in the same ratio
    kept = np.array([0.1, 0.0, 0.3, 0.0, 0.0, 0.0])
    assert out[0] == pytest.approx(kept / kept.sum())
    # no action credited: the posterior as it was; "none" is never removed
    assert out[1] == pytest.approx(proba[1]) and out[2] == pytest.approx(proba[2])
    assert np.allclose(out.sum(1), 1.0)


def test_a_row_whose_credited_mass_is_0_is_left_as_it_was():
    classes = tuple(ACTIONS) + ("none",)
    proba = np.array([[0.0, 1.0, 0.0, 0.0, 0.0, 0.0]])
    grades = np.array([[1.0, 0.0, 0.0, 0.0, 0.0]])
    assert gate(proba, grades, classes) == pytest.approx(proba)


class FavoursPast:
    """A classifier (the accounting under test, not a model) that gives "past" 0.6 and the take's own
    action 0.4: wrong on every take but the past ones, unless the gate removes "past"."""

    classes = CLASSES

    def __init__(self, rule_gate: bool):
        self.hyper = {"rule_gate": rule_gate}

    def predict_proba(self, demos):
        p = np.zeros((len(demos), len(self.classes)))
        for i, d in enumerate(demos):
            p[i, self.classes.index("past")] += 0.6
            p[i, self.classes.index(d.action)] += 0.4
        return p


def test_the_gate_rights_the_takes_whose_wrong_answer_the_rule_rules_out():
    demos = make_demos(3, seed=4)
    grades = grades_by_action(demos)
    assert grades.shape == (len(demos), 5)
    assert grades[0, ACTIONS.index(demos[0].action)] == evaluate(demos[0], demos[0].action)
    gated = np.asarray(CLASSES)[posterior(FavoursPast(True), demos).argmax(1)]
    raw = np.asarray(CLASSES)[posterior(FavoursPast(False), demos).argmax(1)]
    assert list(raw) == ["past"] * len(demos)
    for d, g, row in zip(demos, gated, grades):
        past = row[ACTIONS.index("past")]
        # past is named unless its rule grades the take 0 (then the take's own action, the only other mass)
        assert g == ("past" if past > 0 or d.action == "past" else d.action)
    assert any(g != "past" for g in gated), "the hand-made takes include some that do not pass the other cube"
    row = gen.figures({}, FavoursPast(True), demos)["classifier"]
    assert row["accuracy"] == pytest.approx(np.mean(gated == np.array([d.action for d in demos])))
    assert row["ungated"] == pytest.approx(np.mean([d.action == "past" for d in demos]))
    assert row["accuracy"] > row["ungated"]
