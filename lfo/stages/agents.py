"""The agents stage of ``lfo.train``: every agent performs fixed-seed layouts; report, plots, clips.

``run_agents_stage(action, progress_model, cfg, out_dir, seed)`` trains the policy-gradient
agents on ``lfo/Slide2D-v1`` with the progress model's reward, lets every agent perform the same
30 random layouts (from a seed stream no training ever draws from), grades each demonstration
with the rule-based evaluator and the progress model, times it, and writes into ``out_dir``:
``report.json``, ``report.md``, ``plots/*.png``, ``trajectories/<agent>.json``,
``policies/<agent>.pt`` and ``clips/`` (top-down MP4s and an ``lfo.clips/1`` ``manifest.json``).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from lfo import agents as agent_registry
from lfo.core.demonstration import save_trajectories
from lfo.evaluate import plots
from lfo.evaluate.metrics import spearman, summary
from lfo.evaluate.rules import evaluate
from lfo.sim2d import Sim2D, Table, measure_speed, random_layouts
from lfo.sim2d.render import write_clip
from lfo.utils import atomic
from lfo.utils.errors import InputError

#: Evaluation layouts come from seeds ``EVAL_SEED + seed``; training draws far below this.
EVAL_SEED = 7_000_000

#: The original's automatic-evaluator scores (``../shared/docs/reference.md``): "around" only,
#: original progress function / best of its feedback variants.
REFERENCE_AROUND = {
    "greedy-continuous": (0.19, 0.50), "greedy-discrete": (0.15, 0.37),
    "lookahead-continuous": (0.16, 0.60), "lookahead-discrete": (0.20, 0.65),
    "actor-critic-discrete": (None, 0.70),
}
#: The original's mean human grades (0-10) of its 2-D demonstrations, per action.
REFERENCE_HUMAN = {"closer": 5.4, "away": 6.48, "next_to": 5.55, "past": 6.38, "around": 2.75}
REFERENCE_SECONDS = "greedy 6-12 s, look-ahead 20-120 s per demonstration (2018 laptop)"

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
            _save_policy(agent, out / "policies", name)
        rng = np.random.default_rng(seed)
        demos = []
        for layout in tqdm(layouts, desc=f"{action} {agent.name}", disable=not cfg["progress_bar"], leave=False):
            demos.append(agent.perform(layout, progress_model, sim, rng, time_budget=float(cfg["time_budget"])))
        per_frame = [np.asarray(progress_model.score_poses(d.poses()[None], d.moving)[0], float) for d in demos]
        grades = [evaluate(d, action) for d in demos]
        final = [float(p[-1]) for p in per_frame]
        seconds = [float(d.seconds or 0.0) for d in demos]
        entry.update({
            "evaluator": float(np.mean(grades)), "evaluator_scores": grades,
            "progress": float(np.mean(final)), "progress_values": [round(v, 4) for v in final],
            "seconds_median": float(np.median(seconds)), "seconds": summary(seconds),
            "steps_mean": float(np.mean([len(d.steps) for d in demos])),
            "refused": int(sum(not s.ok for d in demos for s in d.steps)),
            "progress_vs_evaluator_spearman": _finite(spearman(final, grades)),
        })
        results[name] = entry
        demos_by_agent[name] = (agent.name, demos, per_frame, grades)
        save_trajectories(out / "trajectories" / f"{name}.json", demos)
    report = {
        "format": "lfo.agents-report/1", "action": action, "seed": seed, "progress_model": kind,
        "model_version": version, "n_layouts": len(layouts), "layout_seed": EVAL_SEED + seed,
        "speed": sim.speed, "default_agent": cfg["default_agent"], "agents": results,
        "reference": {"around_automatic": {k: list(v) for k, v in REFERENCE_AROUND.items()},
                      "human_grade": REFERENCE_HUMAN.get(action), "seconds": REFERENCE_SECONDS},
    }
    default = results[cfg["default_agent"]]
    report["headline"] = {
        f"evaluator, {default['name']} (target >= 0.9)": round(default["evaluator"], 3),
        f"median s / demo, {default['name']}": round(default["seconds_median"], 4),
        "best agent": max(results.values(), key=lambda e: e["evaluator"])["name"],
    }
    report["plots"] = _plots(report, curves, demos_by_agent, out)
    report["clips"] = _clips(action, demos_by_agent, cfg, version, out)
    atomic.write_json(out / "report.json", report)
    atomic.write_text(out / "report.md", report_markdown(report))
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


def _finite(v: float) -> float | None:
    return None if not np.isfinite(v) else float(v)


def _save_policy(agent, folder: Path, name: str) -> None:
    import torch

    folder.mkdir(parents=True, exist_ok=True)
    with atomic.atomic_path(folder / f"{name}.pt") as tmp:
        torch.save(agent.state_dict(), tmp)
    atomic.write_json(folder / f"{name}.json", {"agent": name, "discrete": agent.discrete, "hidden": agent.hidden,
                                                 "max_moves": agent.max_moves, "seed": agent.seed})


def _plots(report: dict, curves: dict, demos_by_agent: dict, out: Path) -> list[str]:
    action, agents = report["action"], report["agents"]
    written = []
    if curves:
        plots.rl_curves(curves, out / "plots" / "rl_curves.png", f"{action}: policy-gradient average return")
        written.append("plots/rl_curves.png")
    label = {k: v["name"] for k, v in agents.items()}
    plots.bars({label[k]: v["evaluator"] for k, v in agents.items()}, out / "plots" / "scores.png",
               "automatic evaluator (0-1)", f"{action}: score per agent ({report['n_layouts']} layouts)", reference=0.9)
    plots.bars({label[k]: v["seconds_median"] for k, v in agents.items()}, out / "plots" / "times.png",
               "median seconds per demonstration", f"{action}: time per agent", log=True)
    name = report["default_agent"] if report["default_agent"] in demos_by_agent else next(iter(demos_by_agent))
    shown, _, per_frame, _ = demos_by_agent[name]
    plots.progress_along({f"layout {i}": p for i, p in enumerate(per_frame[:8])}, out / "plots" / "progress_along.png",
                         title=f"{action}: progress along {shown} demonstrations")
    written += ["plots/scores.png", "plots/times.png", "plots/progress_along.png"]
    return written


def _clips(action: str, demos_by_agent: dict, cfg: dict, version: str, out: Path) -> str:
    folder = out / "clips"
    clips = []
    for key, (label, demos, per_frame, grades) in demos_by_agent.items():
        k = int(cfg["clips"]) if key == cfg["default_agent"] else int(cfg["clips_per_agent"])
        for i in range(min(k, len(demos))):
            d = demos[i]
            cid = f"{action}-{i:03d}-{label}"
            frames = write_clip(folder / f"{cid}.mp4", d, per_frame[i])
            clips.append({
                "id": cid, "file": f"{cid}.mp4", "action": action, "sentence": d.sentence, "layout": i,
                "agent": label, "model_version": version, "view": "topdown", "frames": frames,
                "progress": round(float(per_frame[i][-1]), 4), "evaluator": float(grades[i]),
                "trajectory": d.to_json(),
            })
    atomic.write_json(folder / "manifest.json", {"format": "lfo.clips/1", "clips": clips})
    return "clips/manifest.json"


def report_markdown(report: dict) -> str:
    """The human-readable report of one action's agents stage."""
    a = report["action"]
    lines = [
        f"# Agents on \"{a}\"",
        "",
        f"{report['n_layouts']} random layouts (seed {report['layout_seed']}, none used in training); "
        f"progress function: {report['progress_model']} ({report['model_version']}); sliding speed "
        f"{report['speed']:.3f} m/s at 30 fps. Automatic evaluator = the rules in `lfo.evaluate.rules` "
        "(0 / 0.5 / 1 per demonstration).",
        "",
        "| agent | evaluator | final progress | median s / demo | moves | refused | original (around, orig. / best) |",
        "|---|---|---|---|---|---|---|",
    ]
    for key, e in report["agents"].items():
        ref = REFERENCE_AROUND.get(e["name"]) if a == "around" else None
        ref_s = "—" if ref is None else " / ".join("—" if v is None else f"{v:.2f}" for v in ref)
        lines.append(f"| {e['name']} | {e['evaluator']:.2f} | {e['progress']:.2f} | {e['seconds_median']:.3f} | "
                     f"{e['steps_mean']:.1f} | {e['refused']} | {ref_s} |")
    lines += [
        "",
        f"The original took {report['reference']['seconds']}. Its human grade of its own 2-D "
        f"\"{a}\" demonstrations: {report['reference']['human_grade']}/10.",
        "",
    ]
    rl = {k: e for k, e in report["agents"].items() if e.get("curve")}
    if rl:
        lines += ["## Search vs policy gradient", "",
                  "| agent | training s | episodes | first-tenth return | last-tenth return |", "|---|---|---|---|---|"]
        for e in rl.values():
            r = [c["return"] for c in e["curve"]]
            k = max(1, len(r) // 10)
            lines.append(f"| {e['name']} | {e['train_seconds']:.0f} | {e['curve'][-1]['episodes']} | "
                         f"{np.mean(r[:k]):.3f} | {np.mean(r[-k:]):.3f} |")
        lines.append("")
    lines += [f"![{p}]({p})" for p in report.get("plots", [])]
    lines += ["", f"Clips: `{report['clips']}` (lfo.clips/1).", ""]
    return "\n".join(lines)


def summary_table(reports: list[dict]) -> str:
    """One markdown table of evaluator scores, agents x actions, from several stage reports."""
    actions = [r["action"] for r in reports]
    agents: list[str] = []
    for r in reports:
        agents += [e["name"] for e in r["agents"].values() if e["name"] not in agents]
    lines = ["| agent | " + " | ".join(actions) + " |", "|---|" + "---|" * len(actions)]
    for name in agents:
        cells = []
        for r in reports:
            e = next((e for e in r["agents"].values() if e["name"] == name), None)
            cells.append("—" if e is None else f"{e['evaluator']:.2f} ({e['seconds_median']:.2f} s)")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def load_report(path) -> dict:
    return json.loads(Path(path).read_text(encoding="utf-8"))
