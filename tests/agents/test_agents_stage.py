"""The agents stage on a tiny budget: report, plots, trajectories, clips manifest."""

import json

import imageio.v2 as imageio
import pytest

from lfo.core.demonstration import Demonstration, load_trajectories
from lfo.evaluate.report import summary_table
from lfo.evaluate.rules import RuleProgress
from lfo.pipeline.stages.agents import run_agents_stage


@pytest.mark.slow
def test_agents_stage_writes_everything(tmp_path):
    cfg = {"agents": ["greedy_continuous", "lookahead_discrete", "reinforce_discrete"], "n_layouts": 2,
           "train_seconds": 1.0, "clips": 1, "clips_per_agent": 1, "progress_bar": False,
           "agent_params": {"reinforce_discrete": {"batch": 4, "max_moves": 4}}}
    rep = run_agents_stage("closer", RuleProgress("closer"), cfg, tmp_path, seed=0, default_agent="greedy_continuous")
    on_disk = json.loads((tmp_path / "report.json").read_text())
    assert on_disk["action"] == "closer" and set(on_disk["agents"]) == set(cfg["agents"])
    g = on_disk["agents"]["greedy_continuous"]
    assert len(g["evaluator_scores"]) == 2 and 0 <= g["evaluator"] <= 1 and g["seconds_median"] > 0
    assert on_disk["agents"]["reinforce_discrete"]["curve"]
    md = (tmp_path / "report.md").read_text()
    assert "| greedy-continuous |" in md and "lookahead-discrete" in md and "6-12 s" in md
    for p in rep["plots"]:
        assert (tmp_path / p).stat().st_size > 1000
    assert "plots/rl_curves.png" in rep["plots"]
    assert len(load_trajectories(tmp_path / "trajectories" / "lookahead_discrete.json")) == 2
    assert (tmp_path / "policies" / "reinforce_discrete.pt").is_file()
    manifest = json.loads((tmp_path / "clips" / "manifest.json").read_text())
    assert manifest["format"] == "lfo.clips/1" and len(manifest["clips"]) == 3
    for c in manifest["clips"]:
        f = tmp_path / "clips" / c["file"]
        assert "h264" in imageio.get_reader(f).get_meta_data()["codec"]
        assert c["view"] == "topdown" and c["frames"] > 1
        Demonstration.from_json(c["trajectory"])
    table = summary_table([on_disk, on_disk | {"action": "away"}])
    assert "| agent | closer | away |" in table and "greedy-continuous" in table


def test_stage_rejects_unknown_settings(tmp_path):
    from lfo.utils.errors import InputError

    with pytest.raises(InputError, match="n_layout"):
        run_agents_stage("closer", RuleProgress("closer"), {"n_layout": 3}, tmp_path)
    with pytest.raises(InputError, match="greedy_continuous"):
        run_agents_stage("closer", RuleProgress("closer"), {"agents": ["teleport"]}, tmp_path)


def test_the_default_agent_performs_with_its_option_params_and_the_others_with_their_own(tmp_path):
    """The default agent (the agent option) joins the agents and gets the option's params; the
    others keep their class's defaults unless agent_params names them."""
    cfg = {"agents": ["greedy_continuous"], "n_layouts": 1, "clips": 0, "clips_per_agent": 0, "progress_bar": False,
           "agent_params": {"greedy_continuous": {"max_steps": 1}}}
    rep = run_agents_stage("closer", RuleProgress("closer"), cfg, tmp_path, seed=0, default_agent="lookahead_discrete",
                           default_params={"width": 2, "max_steps": 2})
    assert list(rep["agents"]) == ["lookahead_discrete", "greedy_continuous"]
    assert rep["default_agent"] == "lookahead_discrete"
    assert rep["agents"]["greedy_continuous"]["steps_mean"] <= 1
    assert rep["agents"]["lookahead_discrete"]["steps_mean"] <= 2
