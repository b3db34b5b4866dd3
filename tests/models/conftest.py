"""Fixtures of the model tests: hand-made demonstrations and tiny trained models (seconds)."""

from __future__ import annotations

import pytest
import torch

from tests.helpers.handmade import make_demos

#: Tiny, single networks (the defaults train ensembles, with the sweep input for around and past).
TINY = {"hidden": 16, "ensemble": 1, "sweep": False}
TINY_CLF = {"hidden": 16, "ensemble": 1}
TINY_TRAIN = {"max_epochs": 3, "batches_per_epoch": 4, "patience": 3}
#: Fewer copies than the defaults (no time warps or scaled copies, one stopped copy): seconds, not minutes.
TINY_DATA = {"warps": [], "stopped": 1, "scale": 0}


@pytest.fixture(scope="session", autouse=True)
def _threads():
    torch.set_num_threads(1)  # the machine's cores are shared; one thread avoids spin-waiting


@pytest.fixture(scope="session")
def demos():
    return make_demos(4, seed=3)


@pytest.fixture(scope="session")
def tiny_progress(demos):
    from lfo.models.progress import train_progress

    model, _ = train_progress(demos, "around", "both", TINY, TINY_TRAIN, TINY_DATA, seed=0,
                              progress_bar=False)
    return model


@pytest.fixture(scope="session")
def tiny_sweep_progress(demos):
    """A tiny progress model whose LSTM is also fed the bearing swept so far (``sweep``)."""
    from lfo.models.progress import train_progress

    model, _ = train_progress(demos, "around", "qual", {**TINY, "sweep": True}, TINY_TRAIN,
                              TINY_DATA, seed=0, progress_bar=False)
    return model


@pytest.fixture(scope="session")
def tiny_start_progress(demos):
    """A tiny progress model on the features measured from the take's start (``qual_start``), with the sweep."""
    from lfo.models.progress import train_progress

    model, _ = train_progress(demos, "around", "qual_start", {**TINY, "sweep": True}, TINY_TRAIN,
                              TINY_DATA, seed=0, progress_bar=False)
    return model


@pytest.fixture(scope="session")
def tiny_ensemble_progress(demos):
    """A tiny progress model of 3 members (``ensemble``), with the sweep input."""
    from lfo.models.progress import train_progress

    model, _ = train_progress(demos, "around", "qual", {**TINY, "sweep": True, "ensemble": 3}, TINY_TRAIN,
                              TINY_DATA, seed=0, progress_bar=False)
    return model


@pytest.fixture(scope="session")
def tiny_views_progress(demos):
    """A tiny progress model read through two views (``qual+qual_start``), two members each, with the sweep."""
    from lfo.models.progress import train_progress

    model, _ = train_progress(demos, "around", "qual+qual_start", {**TINY, "sweep": True, "ensemble": 2}, TINY_TRAIN,
                              TINY_DATA, seed=0, progress_bar=False)
    return model


@pytest.fixture(scope="session")
def tiny_classifier(demos):
    from lfo.models.classifier import train_classifier

    clf, _ = train_classifier(demos, "both", TINY_CLF, TINY_TRAIN, TINY_DATA, seed=0, progress_bar=False)
    return clf
