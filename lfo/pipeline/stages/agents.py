"""The agents stage of ``lfo.train``: every agent performs fixed-seed layouts; report, plots, clips.

``run_agents_stage(action, progress_model, cfg, out_dir, seed)`` trains the policy-gradient
agents (:mod:`lfo.agents.policy`: warm-started from the captured takes, then in the vectorised
``lfo/Slide2DStatic-v1`` with the progress model's reward), lets every agent perform the same
30 random layouts (from a seed stream no training ever draws from), grades each demonstration
with the rule-based evaluator and the progress model, times it, and writes into ``out_dir``:
``report.json``, ``report.md``, ``plots/*.png``, ``trajectories/<agent>.json``,
``policies/<agent>.pt`` (with ``.json`` and the resumable ``.ckpt``), ``tb/agents/`` (TensorBoard
curves) and ``clips/`` (top-down MP4s and an ``lfo.clips/1`` ``manifest.json``).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Optional

import numpy as np
from tqdm import tqdm

from lfo import agents as agent_registry
from lfo.agents.policy import save_policy
from lfo.core.demonstration import save_trajectories
from lfo.evaluate import report as reports
from lfo.sim2d import Sim2D, Table, measure_speed, random_layouts
from lfo.utils import atomic
from lfo.utils.config import section

#: Evaluation layouts come from seeds ``EVAL_SEED + seed``; training draws far below this.
EVAL_SEED = 7_000_000

@dataclass
class AgentsStageConfig:
    """The agents stage of ``lfo.train``: who performs, on how many layouts, within what budgets."""

    agents: list = field(default_factory=agent_registry.names)  # the agents that perform (and the default one)
    n_layouts: int = 30  # unseen random layouts every agent performs
    time_budget: float = 5.0  # seconds per demonstration
    train_seconds: float = 10.0  # training budget of each policy agent (the main job's; 180 is the full training)
    resume: bool = False  # go on from the policies' checkpoints (policies/<agent>.ckpt) of an interrupted run
    clips: int = 3  # top-down clips of the default agent
    clips_per_agent: int = 1  # clips of every other agent
    speed: Optional[float] = None  # m/s; null = the progress model's (measured from the captures) or the default
    agent_params: dict = field(default_factory=dict)  # per-agent argument overrides: {agent: {argument: value}}
    progress_bar: bool = True


def _model_kind(model) -> tuple[str, str]:
    from lfo.evaluate.rules import RuleProgress

    kind = "rules" if isinstance(model, RuleProgress) else "learned"
    return kind, str(getattr(model, "version", "v1"))


def run_agents_stage(action: str, progress_model, cfg: AgentsStageConfig | Mapping | None, out_dir, seed: int = 0,
                     default_agent: str = agent_registry.DEFAULT, default_params: Mapping | None = None,
                     demonstrations: list | None = None) -> dict:
    """Run, grade and report every agent on one action; return the report (also ``report.json``).

    Args:
        action: the action being performed (must match ``progress_model.action``).
        progress_model: a ProgressModel or RuleProgress (begin/extend/score_poses API).
        cfg: the stage's settings (:class:`AgentsStageConfig`; a mapping overrides its defaults).
        out_dir: where the report, plots, trajectories and clips go.
        seed: seeds the layouts, the agents' sampling and the policies.
        default_agent: the agent whose score is the headline (it performs even if not in ``agents``).
        default_params: its arguments (the agent option's ``params``); the others keep their class's
            defaults unless ``agent_params`` names them.
        demonstrations: the captures, to measure the sliding speed when the model has none.
    """
    cfg = section(AgentsStageConfig, cfg, "agents stage")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    params = {str(k): dict(v) for k, v in dict(cfg.agent_params or {}).items()}
    if default_params:
        params.setdefault(default_agent, dict(default_params))
    names = list(cfg.agents)
    if default_agent not in names:
        names.insert(0, default_agent)
    # built before any work, so a bad name or parameter fails at once
    built = {n: agent_registry.make(n, **params.get(n, {})) for n in names}
    speed = cfg.speed or getattr(progress_model, "speed", None) or \
        (measure_speed(demonstrations) if demonstrations else None)
    sim = Sim2D(Table(block_size=float(getattr(progress_model, "block_size", Table().block_size))), speed=speed)
    layouts = random_layouts(int(cfg.n_layouts), EVAL_SEED + seed, sim.table)
    kind, version = _model_kind(progress_model)
    results, curves, demos_by_agent = {}, {}, {}
    for name, agent in built.items():
        entry: dict = {"name": agent.name}
        rng = np.random.default_rng(seed)
        if agent.learns:
            agent.seed = seed
            t0 = time.perf_counter()
            checkpoint = out / "policies" / f"{name}.ckpt"
            if not cfg.resume:
                checkpoint.unlink(missing_ok=True)
            curve = agent.fit(progress_model, sim, seconds=float(cfg.train_seconds), progress_bar=bool(cfg.progress_bar),
                              demonstrations=demonstrations, tb_dir=out / "tb" / "agents", checkpoint=checkpoint)
            entry["train_seconds"] = round(time.perf_counter() - t0, 3)
            entry["warm_start"] = agent.cloned
            entry["curve"] = curve
            curves[agent.name] = curve
            save_policy(agent, out / "policies", name)
            demos = agent.perform_many(layouts, progress_model, sim, time_budget=float(cfg.time_budget))
        else:
            demos = [agent.perform(layout, progress_model, sim, rng, time_budget=float(cfg.time_budget))
                     for layout in tqdm(layouts, desc=f"{action} {agent.name}", disable=not cfg.progress_bar,
                                        leave=False)]
        figures, per_frame, grades = reports.measure(demos, progress_model, action)
        entry.update(figures)
        results[name] = entry
        demos_by_agent[name] = (agent.name, demos, per_frame, grades)
        save_trajectories(out / "trajectories" / f"{name}.json", demos)
    report = {
        "format": "lfo.agents-report/1", "action": action, "seed": seed, "progress_model": kind,
        "model_version": version, "n_layouts": len(layouts), "layout_seed": EVAL_SEED + seed,
        "speed": sim.speed, "default_agent": default_agent, "agents": results,
        "reference": reports.reference(action),
    }
    default = results[default_agent]
    report["headline"] = reports.headline(results, default)
    report["generalisation"] = reports.model_metrics(out, "generalisation")
    report["grades"] = reports.model_metrics(out, "grades")
    report["plots"] = reports.write_figures(report, curves, demos_by_agent, out)
    report["clips"] = reports.write_clips(action, demos_by_agent, default_agent, int(cfg.clips),
                                          int(cfg.clips_per_agent), version, out)
    atomic.write_json(out / "report.json", report)
    atomic.write_text(out / "report.md", reports.report_markdown(report))
    return report
