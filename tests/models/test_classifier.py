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


def test_max_pool_ensemble_and_label_smoothing_train_save_and_load(demos, tmp_path):
    import torch

    from lfo.models.classifier import ClassifierEnsemble, train_classifier

    hyper = {"hidden": 8, "pool": "max", "ensemble": 2, "label_smoothing": 0.1}
    clf, hist = train_classifier(demos, "qual", hyper, {"max_epochs": 2, "batches_per_epoch": 2}, {"warps": [], "rigid": 0},
                                 seed=0, progress_bar=False)
    assert isinstance(clf.net, ClassifierEnsemble) and len(clf.net.members) == 2
    p = clf.predict_proba(demos[:3])
    assert np.allclose(p.sum(1), 1)
    # the ensemble's distribution is the mean of its members'
    x = torch.from_numpy(clf.encoder.encode(demos[0].poses()[None], demos[0].moving))
    with torch.no_grad():
        mean = torch.stack([torch.softmax(m(x)[0, -1], -1) for m in clf.net.members]).mean(0).numpy()
    assert np.allclose(p[0], mean, atol=1e-5)
    again = ActionClassifier.load(clf.save(tmp_path / "e"))
    assert again.hyper["pool"] == "max" and np.allclose(again.predict_proba(demos[:3]), p, atol=1e-6)


def test_a_model_json_without_the_new_keys_loads_as_a_single_net(demos, tmp_path):
    from lfo.models.classifier import ClassifierNet, train_classifier

    single, _ = train_classifier(demos, "qual", {"hidden": 8, "pool": "none", "label_smoothing": 0.0, "ensemble": 1},
                                 {"max_epochs": 1, "batches_per_epoch": 2}, {"warps": [], "rigid": 0}, seed=0,
                                 progress_bar=False)
    folder = single.save(tmp_path / "legacy")
    cfg = json.loads((folder / "model.json").read_text())
    for k in ("pool", "ensemble", "label_smoothing"):
        cfg["hyper"].pop(k, None)
    (folder / "model.json").write_text(json.dumps(cfg))
    again = ActionClassifier.load(folder)
    assert isinstance(again.net, ClassifierNet) and again.net.pool == "none"
    assert np.allclose(again.predict_proba(demos[:2]), single.predict_proba(demos[:2]))


def test_unknown_pool_is_refused():
    from lfo.models.classifier import ClassifierNet

    with pytest.raises(InputError, match="pool"):
        ClassifierNet(4, 8, pool="mean")
