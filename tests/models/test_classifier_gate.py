"""A trained classifier records the rule gate in its model.json; one saved before the key existed reads ungated."""

from __future__ import annotations

import json

import pytest

from lfo.evaluate.rule_gate import gate, grades_by_action, posterior


def test_a_trained_classifier_records_the_gate_and_one_saved_without_it_reads_ungated(tiny_classifier, tmp_path, demos):
    from lfo.models.classifier import ActionClassifier

    clf = tiny_classifier
    assert clf.hyper["rule_gate"] is True  # the default (model.classifier.rule_gate)
    folder = clf.save(tmp_path / "clf")
    cfg = json.loads((folder / "model.json").read_text())
    assert cfg["hyper"]["rule_gate"] is True
    del cfg["hyper"]["rule_gate"]
    (folder / "model.json").write_text(json.dumps(cfg))
    old = ActionClassifier.load(folder)
    assert old.hyper["rule_gate"] is False
    sample = demos[:6]
    assert posterior(old, sample) == pytest.approx(old.predict_proba(sample))
    expected = gate(clf.predict_proba(sample), grades_by_action(sample), tuple(clf.classes))
    assert posterior(clf, sample) == pytest.approx(expected)
