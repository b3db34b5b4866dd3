"""The command runner: schemas refuse what they do not know, earlier overrides still work, --help shows the settings."""

from __future__ import annotations

import subprocess
import sys

import pytest

from lfo.pipeline.commands import compose_config, upgrade_overrides
from lfo.utils.errors import InputError


@pytest.mark.parametrize("overrides, problem", [
    (["task=around", "model.network.hiden=3"], "hiden"),
    (["task=around", "seed=abc"], "abc"),
    (["task=around", "model.training.max_epochs=1.5"], "max_epochs"),
    (["task=around", "agent=teleport"], "lookahead_continuous"),  # the options are listed
    (["task=around", "agent.params.width=2", "agent=greedy_discrete"], "width"),  # greedy has no beam width
    (["task=around", "agents.n_layout=3"], "n_layout"),
    (["task=around", "events.hparams.hiden=3"], "hiden"),
])
def test_the_schema_refuses_unknown_keys_and_wrong_types(overrides, problem):
    with pytest.raises(InputError, match=problem):
        compose_config("train", overrides)


def test_added_and_deleted_keys_are_refused_before_composing():
    for arg in ("+agent.n_layouts=2", "~seed", "+foo=1"):
        with pytest.raises(InputError, match="not allowed"):
            upgrade_overrides("train", ["task=around", arg])


def test_the_agent_option_sets_its_values_over_its_class_defaults():
    cfg = compose_config("train", ["task=around", "agent=greedy_discrete"])
    assert cfg.agent.name == "greedy_discrete"
    assert cfg.agent.params.max_steps == 10 and cfg.agent.params.patience == 2  # the option, then GreedyAgent's default
    cfg = compose_config("perform", ["task=past", "out=x", "agent.params.width=9"])
    assert cfg.agent.name == "lookahead_continuous" and cfg.agent.params.width == 9


def test_events_is_a_pipeline_and_its_old_spelling_is_upgraded():
    argv, notes = upgrade_overrides("train", ["task=events", "task.folds=2", "task.hparams.epochs=3", "data=d"])
    assert argv == ["pipeline=events", "events.folds=2", "events.hparams.epochs=3", "data=d"] and len(notes) == 3
    cfg = compose_config("train", argv)
    assert cfg.pipeline == "events" and cfg.task is None and cfg.events.folds == 2 and cfg.events.hparams.epochs == 3
    assert "task=events" not in upgrade_overrides("perform", ["task=around"])[0]


def test_a_missing_required_value_is_named():
    with pytest.raises(InputError, match="out=... is required"):
        compose_config("perform", ["task=around"])
    with pytest.raises(InputError, match="task"):
        compose_config("score", ["trajectories=t.json"])


def test_help_prints_the_composed_settings(tmp_path):
    r = subprocess.run([sys.executable, "-m", "lfo.train", "task=around", "--help"], cwd=tmp_path, capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0 and "network:" in r.stdout and "hidden: 64" in r.stdout and "augmentation:" in r.stdout
    assert not (tmp_path / "artifacts").exists()


def test_the_old_synth_command_name_still_runs(tmp_path):
    r = subprocess.run([sys.executable, "-m", "lfo.capture.synth", "out=s", "n=1", "seed=2"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "s" / "dataset.json").is_file() and list((tmp_path / "s").rglob("files.param"))
