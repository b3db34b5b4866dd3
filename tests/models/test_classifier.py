"""Action classifier API, persistence and the confusion matrix."""

import json

import numpy as np
import pytest

from lfo.models.classifier import ActionClassifier, confusion_matrix
from lfo.models.datasets import CLASSES
from lfo.utils.errors import InputError


def test_predict_proba_is_a_distribution_over_actions_and_none(tiny_classifier, demos):
    p = tiny_classifier.predict_proba(demos[:4])
    assert p.shape == (4, 6) and np.allclose(p.sum(1), 1) and p.min() >= 0
    assert tiny_classifier.predict(demos[:4])[0] in CLASSES


def test_classifier_round_trip_and_format_check(tiny_classifier, demos, tmp_path):
    folder = tiny_classifier.save(tmp_path / "c")
    again = ActionClassifier.load(folder)
    assert np.allclose(again.predict_proba(demos[:3]), tiny_classifier.predict_proba(demos[:3]))
    cfg = json.loads((folder / "model.json").read_text())
    cfg["classes"] = cfg["classes"][:5]
    (folder / "model.json").write_text(json.dumps(cfg))
    with pytest.raises(InputError, match="classes"):
        ActionClassifier.load(folder)


def test_confusion_matrix_counts_rows_true_columns_predicted():
    m = confusion_matrix([0, 0, 1, 5], [0, 1, 1, 2])
    assert m.shape == (6, 6) and m[0, 0] == 1 and m[0, 1] == 1 and m[1, 1] == 1 and m[5, 2] == 1 and m.sum() == 4
