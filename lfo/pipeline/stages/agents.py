"""The agents stage of ``lfo.train``: every agent performs fixed-seed layouts; report, plots, clips.

``run_agents_stage(action, progress_model, cfg, out_dir, seed)`` trains the policy-gradient
agents on ``lfo/Slide2D-v1`` with the progress model's reward, lets every agent perform the same
30 random layouts (from a seed stream no training ever draws from), grades each demonstration
with the rule-based evaluator and the progress model, times it, and writes into ``out_dir``:
``report.json``, ``report.md``, ``plots/*.png``, ``trajectories/<agent>.json``,
``policies/<agent>.pt`` and ``clips/`` (top-down MP4s and an ``lfo.clips/1`` ``manifest.json``).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from lfo import agents as agent_registry
from lfo.agents.policy import save_policy
from lfo.core.demonstration import save_trajectories
from lfo.evaluate import report as reports
from lfo.sim2d import Sim2D, Table, measure_speed, random_layouts
from lfo.utils import atomic
from lfo.utils.errors import InputError

#: Evaluation layouts come from seeds ``EVAL_SEED + seed``; training draws far below this.
EVAL_SEED = 7_000_000

DEFAULTS = {
    "agents": agent_registry.names(),
    "default_agent": agent_registry.DEFAULT,
    "n_layouts": 30,
    "time_budget": 5.0,  # seconds per demonstration
    "train_seconds": 60.0,  # per policy-gradient agent
    "clips": 3,  # clips of the default agent
    "clips_per_agent": 1,  # clips of every other agent
    "speed": None,  # m/s; None = the progress model's (measured from the captures) or the default
    "agent_params": {},  # per-agent keyword overrides
    "progress_bar": True,
}


def _model_kind(model) -> tuple[str, str]:
    from lfo.evaluate.rules import RuleProgress

    kind = "rules" if isinstance(model, RuleProgress) else "learned"
    return kind, str(getattr(model, "version", "v1"))


def run_agents_stage(action: str, progress_model, cfg: dict | None, out_dir, seed: int = 0) -> dict:
    """Run, grade and report every agent on one action; return the report (also ``report.json``).

    Args:
        action: the action being performed (must match ``progress_model.action``).
        progress_model: a ProgressModel or RuleProgress (begin/extend/score_poses API).
        cfg: overrides of :data:`DEFAULTS` (plain dict; omegaconf containers are converted).
        out_dir: where the report, plots, trajectories and clips go.
        seed: seeds the layouts, the agents' sampling and the policies.
    """
    cfg = _stage_config(cfg)
    demonstrations = cfg.pop("demonstrations", None)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    names = list(cfg["agents"])
    if cfg["default_agent"] not in names:
        names.insert(0, cfg["default_agent"])
    # built before any work, so a bad name or parameter fails at once
    built = {n: agent_registry.make(n, **cfg["agent_params"].get(n, {})) for n in names}
    speed = cfg["speed"] or getattr(progress_model, "speed", None) or \
        (measure_speed(demonstrations) if demonstrations else None)
    sim = Sim2D(Table(block_size=float(getattr(progress_model, "block_size", Table().block_size))), speed=speed)
    layouts = random_layouts(int(cfg["n_layouts"]), EVAL_SEED + seed, sim.table)
    kind, version = _model_kind(progress_model)
    results, curves, demos_by_agent = {}, {}, {}
    for name, agent in built.items():
        entry: dict = {"name": agent.name}
        if agent.learns:
            agent.seed = seed
            t0 = time.perf_counter()
            curve = agent.fit(progress_model, sim, seconds=float(cfg["train_seconds"]),
                              progress_bar=bool(cfg["progress_bar"]))
            entry["train_seconds"] = round(time.perf_counter() - t0, 3)
            entry["curve"] = curve
            curves[agent.name] = curve
            save_policy(agent, out / "policies", name)
        rng = np.random.default_rng(seed)
        demos = []
        for layout in tqdm(layouts, desc=f"{action} {agent.name}", disable=not cfg["progress_bar"], leave=False):
            demos.append(agent.perform(layout, progress_model, sim, rng, time_budget=float(cfg["time_budget"])))
        figures, per_frame, grades = reports.measure(demos, progress_model, action)
        entry.update(figures)
        results[name] = entry
        demos_by_agent[name] = (agent.name, demos, per_frame, grades)
        save_trajectories(out / "trajectories" / f"{name}.json", demos)
    report = {
        "format": "lfo.agents-report/1", "action": action, "seed": seed, "progress_model": kind,
        "model_version": version, "n_layouts": len(layouts), "layout_seed": EVAL_SEED + seed,
        "speed": sim.speed, "default_agent": cfg["default_agent"], "agents": results,
        "reference": reports.reference(action),
    }
    default = results[cfg["default_agent"]]
    report["headline"] = reports.headline(results, default)
    report["plots"] = reports.write_figures(report, curves, demos_by_agent, out)
    report["clips"] = reports.write_clips(action, demos_by_agent, cfg["default_agent"], int(cfg["clips"]),
                                          int(cfg["clips_per_agent"]), version, out)
    atomic.write_json(out / "report.json", report)
    atomic.write_text(out / "report.md", reports.report_markdown(report))
    return report


def _stage_config(cfg) -> dict:
    """Merge ``cfg`` over :data:`DEFAULTS`. Accepts an agent group node (``name`` = the default
    agent, ``params`` = its parameters) and ``demonstrations`` (captures, for the speed)."""
    cfg = _plain(cfg or {})
    demos = cfg.pop("demonstrations", None)
    if "name" in cfg:
        cfg.setdefault("default_agent", cfg.pop("name"))
    params = cfg.pop("params", None)
    unknown = sorted(set(cfg) - set(DEFAULTS))
    if unknown:
        raise InputError(f"agents stage: unknown settings {unknown}; expected some of {sorted(DEFAULTS)}")
    merged = {**DEFAULTS, **cfg}
    merged["agent_params"] = dict(merged["agent_params"] or {})
    if params:
        merged["agent_params"].setdefault(merged["default_agent"], dict(params))
    merged["demonstrations"] = demos
    return merged


def _plain(cfg) -> dict:
    try:
        from omegaconf import DictConfig, OmegaConf

        if isinstance(cfg, DictConfig):
            cfg = OmegaConf.to_container(cfg, resolve=True)
    except ImportError:  # omegaconf ships with hydra, a core dependency
        pass
    return dict(cfg)
