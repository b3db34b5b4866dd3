"""The rules against what people actually did in the real captures (skipped without the data)."""

import numpy as np
import pytest

from lfo.capture.demos import load_captures
from lfo.evaluate.rules import evaluate

pytestmark = pytest.mark.shared_data


@pytest.fixture(scope="module")
def demos(shared_data):
    return load_captures(shared_data / "ecat").demos


@pytest.mark.parametrize("action", ["closer", "away", "next_to", "past"])
def test_people_pass_the_rules_of_what_they_were_asked(demos, action):
    own = [d for d in demos if d.action == action]
    assert len(own) >= 10
    assert np.mean([evaluate(d, action) for d in own]) >= 0.85


def test_rules_tell_opposite_actions_apart(demos):
    closer = [d for d in demos if d.action == "closer"]
    away = [d for d in demos if d.action == "away"]
    assert np.mean([evaluate(d, "away") for d in closer]) <= 0.05
    assert np.mean([evaluate(d, "closer") for d in away]) <= 0.05
