"""Training on the embedded synthetic default set, in a small configuration, separates actions.

Held-out = whole demonstrations not used for training. Slow (~30 s): it generates (once, then
cached) and reads the synthetic sessions, and trains a small progress model and classifier.
"""

import numpy as np
import pytest

from lfo.core.actions import ACTIONS
from lfo.evaluate.heldout import progress_metrics
from lfo.models.classifier import train_classifier
from lfo.models.datasets import split_by_demo
from lfo.models.progress import train_progress

pytestmark = pytest.mark.slow

SMALL = {"hidden": 32, "ensemble": 1, "sweep": False}
SMALL_CLF = {"hidden": 32, "ensemble": 1}
SMALL_TRAIN = {"max_epochs": 12, "patience": 4, "batches_per_epoch": 12}
SMALL_DATA = {"rigid": 1, "warps": [1.6], "scale": 0, "departures": []}


@pytest.fixture(scope="module")
def split():
    from lfo.capture.demos import load_captures
    from lfo.synth.default_data import default_dataset

    demos = load_captures(default_dataset(0), margin=15).demos
    assert {d.action for d in demos} == set(ACTIONS)
    tr, te = split_by_demo(demos, 0.25, seed=0)
    return [demos[i] for i in tr], [demos[i] for i in te]


def test_progress_model_separates_own_action_from_others_and_reversed(split):
    train, test = split
    model, hist = train_progress(train, "closer", "both", SMALL, SMALL_TRAIN, SMALL_DATA, seed=0, progress_bar=False)
    m = progress_metrics(model, test)
    assert m["n_own"] >= 4 and m["n_other"] >= 16
    assert m["auc_other"] >= 0.95, m
    assert m["auc_reversed"] >= 0.95, m
    assert m["spearman_median"] >= 0.8, m
    # VOC along the whole take, and the gap a curve that only rises cannot fake: performances end
    # well above the takes that do not perform "closer"
    assert m["voc_median"] >= 0.6 and m["gap_rule"] >= 0.5, m
    from lfo.evaluate.metrics import voc

    curves = model.progress([d for d in test if d.action == "closer"])
    assert m["voc_median"] == pytest.approx(float(np.median([voc(c) for c in curves])))


def test_classifier_tells_the_five_actions_apart(split):
    train, test = split
    clf, _ = train_classifier(train, "both", SMALL_CLF, SMALL_TRAIN, SMALL_DATA, seed=0, progress_bar=False)
    pred = clf.predict_proba(test).argmax(1)
    true = np.array([ACTIONS.index(d.action) for d in test])
    assert np.mean(pred == true) >= 0.9  # small configuration; the full one is measured in docs/models.md
