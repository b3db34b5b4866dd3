"""Each action's progress model on its own feature set (``model.features``), the classifier on the run's."""

from __future__ import annotations

import pytest
from omegaconf import OmegaConf

from lfo.core.actions import ACTIONS
from lfo.models.config import model_config
from lfo.pipeline.commands import compose_config
from lfo.pipeline.stages.models import features_of
from lfo.utils.errors import InputError


def _chosen(overrides: list[str]) -> tuple[str, dict]:
    cfg = compose_config("train", ["task=around", *overrides])
    model = model_config(OmegaConf.to_object(cfg.model))
    return cfg.features, {a: features_of(model, a, cfg.features) for a in ACTIONS}


def test_the_defaults_are_the_sets_each_action_measured_best_on():
    run, chosen = _chosen([])
    assert run == "qual_reld_orient"
    assert chosen == {"closer": "qual", "away": "qual_reld+qual", "next_to": "qual_reld_orient",
                      "past": "qual_start", "around": "qual_reld_orient"}


def test_a_null_entry_follows_the_run_and_a_named_one_overrides_it():
    run, chosen = _chosen(["features=qual_start", "model.features.away=quant", "model.features.closer=null"])
    assert run == "qual_start"
    assert chosen["away"] == "quant" and chosen["closer"] == "qual_start" and chosen["next_to"] == "qual_start"
    assert chosen["past"] == "qual_start"


def test_an_unknown_set_is_refused_with_the_sets_it_could_be():
    model = model_config({"features": {"away": "qual_typo"}})
    with pytest.raises(InputError, match="unknown feature set 'qual_typo'; expected one of qual, quant"):
        features_of(model, "away", "qual")
    model = model_config({"features": {"Away": "quant"}})  # the action's spellings are parsed
    assert features_of(model, "away", "qual") == "quant"


def test_views_are_named_with_a_plus_and_each_view_is_checked():
    run, chosen = _chosen(["model.features.next_to=qual+qual_reld_orient", "model.network.ensemble.next_to=[1,2]"])
    assert chosen["next_to"] == "qual+qual_reld_orient"
    with pytest.raises(InputError, match="unknown feature set 'qual_typo'"):
        features_of(model_config({"features": {"away": "qual+qual_typo"}}), "away", "qual")
    with pytest.raises(InputError, match="named twice"):
        features_of(model_config({"features": {"away": "qual+qual"}}), "away", "qual")


@pytest.mark.parametrize("override, message", [
    ("model.features.away=qual+qaul", "unknown feature set 'qaul'"),
    ("model.features.away=qual", "ensemble of away: 2 counts for a feature set of 1 view"),
    ("features=qual+qual_reld", "unknown feature set 'qual\\+qual_reld'"),  # the classifier reads one set
])
def test_lfo_train_refuses_a_bad_feature_setting_before_writing_anything(tmp_path, override, message):
    from lfo.pipeline.train import train

    cfg = compose_config("train", ["task=away", "stage=models", f"artifacts={tmp_path / 'art'}", override])
    with pytest.raises(InputError, match=message):
        train(cfg)
    assert not (tmp_path / "art").exists()
