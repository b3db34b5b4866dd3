"""A take turned or shifted on the table scores the same: exactly with ``qual_inv`` (no table
compass), for any trained network, since its rows are identical."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from lfo.models.datasets import rigid_transform
from lfo.models.progress import train_progress
from tests.models.conftest import TINY, TINY_DATA, TINY_TRAIN


@pytest.fixture(scope="module")
def inv_model(demos):
    model, _ = train_progress(demos, "closer", "qual_inv", TINY, TINY_TRAIN, TINY_DATA, seed=0, progress_bar=False)
    return model


def _turned(d, angle, mirror=False):
    fr = rigid_transform(d.poses(), angle, np.array([0.06, -0.05]), mirror, d.poses()[0, 1 - d.moving, :2])
    return dataclasses.replace(d, frames=fr, start=fr[0].copy(), steps=None)


def test_a_turned_take_scores_exactly_the_same(inv_model, demos):
    takes = [dataclasses.replace(d, frames=d.poses(), steps=None) for d in demos]
    base = inv_model.final_progress(takes)
    for angle in (0.4, 1.9, -2.7):
        np.testing.assert_allclose(inv_model.final_progress([_turned(d, angle) for d in takes]), base, atol=1e-5)
    curves = inv_model.progress(takes[:3])
    turned = inv_model.progress([_turned(d, 1.1) for d in takes[:3]])
    for a, b in zip(curves, turned):
        np.testing.assert_allclose(a, b, atol=1e-5)
