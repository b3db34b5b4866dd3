"""The forgetting guard of the grade update: grades that contradict the captures cannot undo them.

A small real progress model of "closer" is told, by grades, that its own captured takes are
failures (grade 0). Unguarded, the update drags those takes' final progress down; guarded, only
as much of the update is kept as leaves the replayed captures' figures within 0.02.
"""

from __future__ import annotations

import copy

import pytest

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def model_and_takes():
    from lfo.capture.demos import load_captures
    from lfo.models.progress import train_progress
    from lfo.synth.default_data import default_dataset

    demos = load_captures(default_dataset(0), margin=15).demos
    model, _ = train_progress(demos, "closer", "qual", {"hidden": 32, "ensemble": 1, "sweep": False},
                              {"max_epochs": 12, "patience": 4, "batches_per_epoch": 12},
                              {"rigid": 1, "warps": [1.6], "scale": 0, "departures": []}, seed=0, progress_bar=False)
    return model, demos


def _contradicting(demos):
    from lfo.models.ranking import Graded

    own = [d for d in demos if d.action == "closer"]
    return [Graded(d, (0.0, 1.0)) for d in own[:6]] + [Graded(d, (9.0, 10.0)) for d in demos if d.action == "away"][:6]


def test_the_guard_keeps_the_captures_figures_where_the_grades_would_drag_them(model_and_takes):
    from lfo.pipeline.grades_feedback import GUARDED, _guarded, guard_figures, guard_styles, guarded_update

    base_model, demos = model_and_takes
    styles = guard_styles(4)
    settings = {"epochs": 12, "lr": 3e-3, "rank_weight": 0.25, "point_weight": 2.0, "full_at": 10.0, "seed": 0}
    free = copy.deepcopy(base_model)
    guarded = copy.deepcopy(base_model)
    before = guard_figures(base_model, demos, styles)
    hist_free = guarded_update(free, _contradicting(demos), demos, guard=None, **settings)
    hist = guarded_update(guarded, _contradicting(demos), demos, guard=0.02, styles=styles, watch_every=0, **settings)
    unguarded = _guarded(free, demos)
    assert "guard" not in hist_free
    assert any(unguarded[k] < before[k] - 0.02 for k in GUARDED), (before, unguarded)  # the grades do drag them
    g = hist["guard"]
    assert set(before) == {*GUARDED, "styles/final_ge_0.8", "styles/auc_other"}
    assert g["before"] == pytest.approx(before) and g["share"] < 1.0 and g["styles"] == len(styles)
    assert all(g["after"][k] >= before[k] - 0.02 for k in before), g  # the scripted styles' figures too
    assert guard_figures(guarded, demos, styles) == pytest.approx(g["after"])  # the model is left with the weights measured


def test_the_guard_styles_are_not_the_generalisation_tables():
    """The table's synthetic-style set is seeded like the run; the guard's has its own seed, so
    the figures reported after an update are on takes the guard never looked at."""
    from lfo.pipeline.grades_feedback import guard_styles
    from lfo.synth.default_data import style_demos
    from lfo.synth.performer import STYLES

    guard = guard_styles(4)
    table = style_demos(sorted(STYLES), 4, 0)
    assert len(guard) == len(table) == 4 * 5 * len(STYLES)
    starts = {tuple(map(tuple, d.start)) for d in table}
    assert not starts & {tuple(map(tuple, d.start)) for d in guard}


def test_the_guard_holds_the_figures_it_is_told_to(model_and_takes):
    """``figures`` picks what the guard measures and holds; the held-out figures include final
    progress on the takes the action's rule grades 1 (a partial take may rightly drop)."""
    from lfo.pipeline.grades_feedback import HELD_OUT_KEYS, guarded_update, held_out_figures

    base_model, demos = model_and_takes
    figures = ("final_ge_0.8_fraction_rule_1", "auc_other")
    model = copy.deepcopy(base_model)
    settings = {"epochs": 4, "lr": 3e-3, "rank_weight": 0.25, "point_weight": 2.0, "full_at": 10.0,
                "success": (7.0, 0.8), "seed": 0}
    hist = guarded_update(model, _contradicting(demos), demos, guard=0.02, figures=figures, watch_every=0,
                          **settings)
    g = hist["guard"]
    assert set(g["before"]) == set(figures) == set(g["after"])
    assert all(g["after"][k] >= g["before"][k] - 0.02 for k in figures), g
    held = held_out_figures(base_model, demos)
    assert "final_ge_0.8_fraction_rule_1" in HELD_OUT_KEYS and 0.0 <= held["final_ge_0.8_fraction_rule_1"] <= 1.0


def test_the_guard_watches_training_takes_it_keeps_out_of_the_replay(model_and_takes):
    """With ``watch_every=K`` every K-th training take of each action is not replayed but watched: the
    guard holds their mean final progress and "final >= 0.8", which the update does not anchor."""
    from lfo.pipeline.grades_feedback import GUARD_WATCH, guarded_update, watched_apart

    base_model, demos = model_and_takes
    kept, watched = watched_apart(demos, 4)
    own = [d for d in demos if d.action == "closer"]
    assert len(kept) + len(watched) == len(demos) and not {id(d) for d in kept} & {id(d) for d in watched}
    assert sum(d.action == "closer" for d in watched) == len(own) // 4
    assert watched_apart(demos, 0) == (demos, []) and GUARD_WATCH == 0  # off by default
    settings = {"epochs": 12, "lr": 3e-3, "rank_weight": 0.25, "point_weight": 2.0, "full_at": 10.0, "seed": 0}
    model = copy.deepcopy(base_model)
    g = guarded_update(model, _contradicting(demos), demos, guard=0.02, watch_every=4, **settings)["guard"]
    assert g["watched"] == len(watched)
    assert {"watch/final_mean", "watch/final_ge_0.8"} <= set(g["before"])
    assert all(g["after"][k] >= g["before"][k] - 0.02 for k in g["before"]), g
