import math

import numpy as np
import pytest

from lfo.core.demonstration import Demonstration, Step
from lfo.evaluate.rules import RuleProgress, evaluate
from lfo.sim2d import Sim2D, random_layouts
from lfo.utils.errors import InputError

BS = 0.1524
STATIC = (0.0, 0.0, 0.0)


def demo(*targets, start=(-4 * BS, 0.0, 0.0)):
    sim = Sim2D(speed=0.3)
    return sim.demonstration(np.array([start, STATIC]), 0, [Step(0, (x, y, 0.0)) for x, y in targets])


def arc(deg, r=2 * BS, n=24):
    a = np.radians(np.linspace(180, 180 - deg, n + 1))[1:]
    return [(r * math.cos(t), r * math.sin(t)) for t in a]


CASES = {
    "closer": ([(-2 * BS, 0.0)], [(-3.5 * BS, 0.0)], [(-6 * BS, 0.0)]),
    "away": ([(-6 * BS, 0.0)], [(-4.7 * BS, 0.0)], [(-3 * BS, 0.0)]),
    "next_to": ([(-1.2 * BS, 0.0)], [(-1.9 * BS, 0.0)], [(-4 * BS, 2 * BS)]),
    "past": ([(-4 * BS, 1.5 * BS), (3 * BS, 1.5 * BS)], [(-4 * BS, 1.5 * BS), (0.5 * BS, 1.5 * BS)],
             [(-4 * BS, 1.5 * BS), (-1 * BS, 1.5 * BS)]),
    "around": ([(-2 * BS, 0.0), *arc(320)], [(-2 * BS, 0.0), *arc(200)], [(-2 * BS, 0.0), *arc(90)]),
}


@pytest.mark.parametrize("action", list(CASES))
def test_rules_grade_clear_partial_and_wrong(action):
    full, part, wrong = CASES[action]
    assert evaluate(demo(*full), action) == 1.0
    assert evaluate(demo(*part), action) == 0.5
    assert evaluate(demo(*wrong), action) == 0.0


def _ends(x, y, yaw_deg):
    """A demonstration that slides A from 4 block sizes off straight to (x, y) with yaw ``yaw_deg``."""
    sim = Sim2D(speed=0.3)
    return sim.demonstration(np.array([(-4 * BS, 0.0, 0.0), STATIC]), 0, [Step(0, (x, y, math.radians(yaw_deg)))])


@pytest.mark.parametrize("x, y, yaw, grade", [
    (-1.25 * BS, 0.0, 19.0, 1.0),       # beside it, 19 degrees askew: aligned
    (-1.25 * BS, 0.0, 20.0, 1.0),       # exactly at the bound
    (-1.25 * BS, 0.0, 21.0, 0.5),       # 21 degrees askew: it came up to the cube, but not square with it
    (-1.25 * BS, 0.0, 45.0, 0.5),       # touching with a corner, diagonal: not side by side
    (-1.25 * BS, 0.0, 89.0, 1.0),       # a quarter turn less a degree: aligned
    (-1.25 * BS, 0.0, 91.0, 1.0),
    (-1.3 * BS, 0.0, 0.0, 1.0),         # centres 1.3 apart: the largest adjacent distance
    (-1.31 * BS, 0.0, 0.0, 0.5),        # just beyond
    (-1.0 * BS, 1.0 * BS, 0.0, 0.5),    # corner to corner, centres 1.41 apart
])
def test_next_to_is_adjacent_and_aligned(x, y, yaw, grade):
    assert evaluate(_ends(x, y, yaw), "next_to") == grade


def test_next_to_progress_is_low_when_the_ending_is_askew():
    m = RuleProgress("next_to")
    aligned, askew = m.final_progress([_ends(-1.15 * BS, 0.0, 0.0), _ends(-1.3 * BS, 0.0, 45.0)])
    assert aligned >= 0.95 and askew <= 0.6


def test_next_to_requires_not_adjacent_before():
    d = demo((-1.3 * BS, 0.2 * BS), start=(-1.3 * BS, 0.0, 0.0))
    assert evaluate(d, "next_to") == 0.0


def test_around_with_contact_is_partial():
    touching = arc(330, r=1.0 * BS + 1e-4, n=60)  # the mover rubs B all the way round (rotated squares)
    d = demo((-BS - 1e-4, 0.0), *touching)
    assert evaluate(d, "around") == 0.5


def test_captured_demo_graded_on_its_span():
    frames = np.zeros((40, 2, 3))
    frames[:, 0, 0] = -4 * BS
    frames[10:30, 0, 0] = np.linspace(-4 * BS, -2 * BS, 20)
    frames[30:, 0, 0] = -6 * BS  # after the span the block is taken away again
    d = Demonstration(start=frames[0], frames=frames, source={"span": [110, 129], "frame0": 100})
    assert evaluate(d, "closer") == 1.0
    d.source = None
    assert evaluate(d, "closer") == 0.0


@pytest.mark.parametrize("action", ["closer", "away", "next_to", "past", "around"])
def test_rule_progress_incremental_equals_whole_sequence(action):
    m = RuleProgress(action)
    layout = random_layouts(1, 3)[0]
    sim = Sim2D()
    rng = np.random.default_rng(0)
    targets = np.column_stack([rng.uniform(-0.6, 0.6, (40, 2)), rng.uniform(-0.7, 0.7, 40)])
    targets = targets[sim.check_moves(layout.blocks, 0, targets)][:5]
    segs, n = sim.move_frames(layout.blocks, 0, targets)
    state = m.begin(layout.blocks[None], 0)
    p_end, states = m.extend(state, segs)
    whole = m.score_poses(np.concatenate([np.broadcast_to(layout.blocks, (len(segs), 1, 2, 3)), segs], 1), 0)
    assert np.allclose(p_end, whole[:, -1])
    assert np.all((whole >= 0) & (whole <= 1))
    # continuing one selected state equals scoring the longer sequence
    more = segs[:1, :5] * 0 + segs[0, -1]
    more[:, :, 0, :2] += np.linspace(0, 0.05, 5)[None, :, None]
    p2, _ = m.extend(states.select(0), more)
    seq = np.concatenate([layout.blocks[None, None], segs[:1], more], 1)
    assert p2[0] == pytest.approx(m.score_poses(seq, 0)[0, -1])
    with pytest.raises(InputError, match="not both"):  # as ProgressModel.extend
        m.extend(state, segs, at=n - 1, lengths=n)


def test_rule_progress_high_means_rule_passes():
    for action, (full, part, wrong) in CASES.items():
        m = RuleProgress(action)
        scores = m.final_progress([demo(*full), demo(*part), demo(*wrong)])
        assert scores[0] >= 0.95 > scores[1] > scores[2], (action, scores)
        assert scores[2] < scores[0] - 0.4, (action, scores)
