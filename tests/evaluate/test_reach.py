"""Reach copies: the mover's path scaled about its own start, kept only where the action's rule still grades it done."""

from __future__ import annotations

import numpy as np
import pytest

from lfo.evaluate.reach import reach_copies
from lfo.evaluate.rules import evaluate, measure
from lfo.models.datasets import span_frames
from lfo.utils.errors import InputError
from tests.helpers.handmade import make_demos


def test_copies_start_where_the_take_starts_and_still_perform_it():
    demos = make_demos(4, seed=7)
    rng = np.random.default_rng(0)
    made = 0
    for origin in demos:
        before = origin.frames.copy()
        for c in reach_copies([origin], ["closer", "away"], 3, 0.4, 1.3, rng):
            made += 1
            assert c.action == origin.action in ("closer", "away")
            assert evaluate(c, c.action) == 1.0 and 0.4 <= c.source["reach"] <= 1.3
            np.testing.assert_array_equal(c.frames[:, 1 - c.moving], origin.frames[:, 1 - origin.moving])  # B stays
            s0, _ = span_frames(c)
            np.testing.assert_allclose(c.frames[s0, c.moving], origin.frames[s0, c.moving], atol=1e-12)  # its start stays
            q, q0 = measure(c.frames, c.moving, c.block_size), measure(origin.frames, origin.moving, origin.block_size)
            if abs(c.source["reach"] - 1) > 0.1:
                assert abs(q["d1"] - q0["d1"]) > 0.05  # where it ends moves
        np.testing.assert_array_equal(origin.frames, before)  # the take itself is untouched
    assert made > 0


def test_a_copy_that_no_longer_performs_the_action_is_dropped():
    """Scaled to a tenth, a closer take barely moves: its rule grades it below 1, so none is kept."""
    demos = [d for d in make_demos(3, seed=1) if d.action == "closer"]
    assert reach_copies(demos, ["closer"], 2, 0.05, 0.1, np.random.default_rng(0)) == []
    assert reach_copies(demos, ["away"], 2, 0.4, 1.3, np.random.default_rng(0)) == []  # not asked for


def test_bad_settings_are_refused():
    with pytest.raises(InputError, match="reach_range"):
        reach_copies([], ["closer"], 1, 1.2, 0.8, np.random.default_rng(0))
    with pytest.raises(InputError):
        reach_copies([], ["sideways"], 1, 0.5, 1.0, np.random.default_rng(0))
