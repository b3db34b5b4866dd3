import numpy as np
import pytest

from lfo import agents
from lfo.core.demonstration import Demonstration
from lfo.evaluate.rules import RuleProgress, evaluate
from lfo.sim2d import Sim2D, random_layouts
from lfo.utils.errors import InputError

SEARCH = ["greedy_continuous", "greedy_discrete", "lookahead_continuous", "lookahead_discrete"]
LAYOUTS = random_layouts(4, 99)


def test_registry_lists_names_on_failure():
    assert set(SEARCH) <= set(agents.names()) and len(agents.names()) == 8
    with pytest.raises(InputError, match="greedy_continuous"):
        agents.make("nope")
    with pytest.raises(InputError, match="bad parameters"):
        agents.make("greedy_continuous", wings=3)


@pytest.mark.parametrize("name", SEARCH)
@pytest.mark.parametrize("action", ["closer", "around"])
def test_search_agents_improve_progress(name, action):
    model, sim = RuleProgress(action), Sim2D()
    agent = agents.make(name)
    rng = np.random.default_rng(0)
    for layout in LAYOUTS[:2]:
        d = agent.perform(layout, model, sim, rng, time_budget=3.0)
        assert isinstance(d, Demonstration) and d.planner == agent.name and d.seconds > 0
        assert d.steps and all(s.ok for s in d.steps)
        final = model.final_progress([d])[0]
        assert final > 0.5
        assert final == pytest.approx(d.steps[-1].progress, abs=1e-9)  # the recorded progress is exact
        prog = [s.progress for s in d.steps]
        start = model.score_poses(layout.blocks[None, None], layout.moving)[0, 0]
        assert prog[-1] == max(prog) > start  # it ends at the best progress it reached
        assert evaluate(d, action) >= 0.5


def test_search_is_deterministic_for_a_seed():
    model, sim = RuleProgress("past"), Sim2D()
    a = agents.make("greedy_continuous").perform(LAYOUTS[0], model, sim, np.random.default_rng(5))
    b = agents.make("greedy_continuous").perform(LAYOUTS[0], model, sim, np.random.default_rng(5))
    assert [s.to for s in a.steps] == [s.to for s in b.steps]


def test_time_budget_stops_search():
    model, sim = RuleProgress("around"), Sim2D()
    d = agents.make("lookahead_continuous").perform(LAYOUTS[1], model, sim, np.random.default_rng(0), time_budget=0.0)
    assert d.steps == []


def test_min_gain_by_action():
    """The search agents stop on smaller gains for "around" than for the other actions (see MIN_GAIN)."""
    from lfo.agents.base import MIN_GAIN, min_gain_for

    agent = agents.make("lookahead_continuous")
    assert min_gain_for(agent.min_gain, "around") == MIN_GAIN["around"] < min_gain_for(agent.min_gain, "past") == 0.03
    assert min_gain_for(0.01, "around") == 0.01  # a number applies to every action
    assert min_gain_for({"past": 0.1}, "past") == 0.1 and min_gain_for({"past": 0.1}, "closer") == 0.03
    with pytest.raises(InputError, match="min_gain"):
        agents.make("greedy_continuous", min_gain="lots")
    # a larger minimum gain can only end a search sooner (same layout, model and seed)
    model, sim = RuleProgress("around"), Sim2D()
    steps = [len(agents.make("greedy_continuous", min_gain=g).perform(LAYOUTS[0], model, sim,
                                                                      np.random.default_rng(0)).steps)
             for g in (0.003, 0.5)]
    assert steps[1] <= steps[0] and steps[1] <= 3
