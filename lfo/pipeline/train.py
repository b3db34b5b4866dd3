"""``lfo.train`` as a library call: capture -> models -> agents (or the event slot model), one folder.

Loads the demonstrations (the embedded synthetic default set, or ``data=DIR``), runs the
configured stages (:mod:`lfo.pipeline.stages`) into the task's artifacts folder with the resolved
config beside them, and writes ``summary.json`` with each stage's headline figures.
"""

from __future__ import annotations

import time
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from lfo.pipeline.artifacts import artifacts_dir, staged
from lfo.utils.atomic import write_text
from lfo.utils.errors import InputError
from lfo.utils.jsonable import jsonable

STAGES = ("models", "agents", "all")
PIPELINES = ("actions", "events")
#: Named embedded data sets (``data=rendered``); anything else is a path.
DEFAULT_DATA = {"synthetic": "geometric", "rendered": "rendered"}


def load_demonstrations(data: str | None, seed: int):
    """Demonstrations from ``data`` (ECAT sessions) or from the embedded synthetic default set.

    ``data`` null/``synthetic`` = the fast geometric set; ``rendered`` = the set rendered in
    MuJoCo and read back through cv2.aruco (generated once, then cached).
    """
    from lfo.capture.demos import load_captures
    from lfo.synth.default_data import default_dataset

    if not data or data in DEFAULT_DATA:
        path = default_dataset(seed=0, mode=DEFAULT_DATA.get(data, "geometric"))
    else:
        path = Path(data)
    if not path.exists():
        raise InputError("no such file or folder", path)
    result = load_captures(path)
    if not result.demos:
        raise InputError("no annotated demonstrations found", path)
    return path, result


def check(cfg: DictConfig) -> str:
    """What the schema cannot say about a composed train config; returns the task's folder name."""
    from lfo.core.actions import ACTIONS

    if cfg.stage not in STAGES:
        raise InputError(f"stage={cfg.stage!r}: expected one of {', '.join(STAGES)}")
    if cfg.pipeline not in PIPELINES:
        raise InputError(f"pipeline={cfg.pipeline!r}: expected one of {', '.join(PIPELINES)}")
    if cfg.pipeline == "events":
        return "events"
    if cfg.task is None:
        raise InputError(f"task=<action> is required: one of {', '.join(ACTIONS)} (or pipeline=events for the "
                         "event slot model)")
    check_features(cfg)
    return str(cfg.task.name)


def check_features(cfg: DictConfig) -> None:
    """Every action's feature set (views too) and its ensemble counts, checked before anything is written:
    a bad ``model.features.away=qual+qaul`` is refused without leaving a half-made artifacts folder."""
    from lfo.core.actions import ACTIONS
    from lfo.features.encode import check_set
    from lfo.models.config import model_config
    from lfo.models.progress import ensemble_size
    from lfo.models.views import view_sets
    from lfo.pipeline.stages.models import features_of

    check_set(str(cfg.features))
    model = model_config(OmegaConf.to_object(cfg.model))
    for action in ACTIONS:
        ensemble_size(model.network.ensemble, action, len(view_sets(features_of(model, action, cfg.features))))


def train(cfg: DictConfig, multirun: bool = False) -> dict:
    """Run the configured stages; return the summary that is also written to ``summary.json``.

    ``multirun``: this run is one job of a ``-m`` sweep (its artifacts get a folder of their own).
    """
    name = check(cfg)
    out = artifacts_dir(cfg.artifacts, name, seed=cfg.seed, multirun=multirun)
    if not multirun:
        out.mkdir(parents=True, exist_ok=True)
        return _train(cfg, name, out, out)
    with staged(out) as work:  # a sweep job's folder appears whole or not at all
        return _train(cfg, name, out, work)


def _train(cfg: DictConfig, name: str, out: Path, work: Path) -> dict:
    """The stages, writing into ``work`` (``out`` itself, or the sweep job's staging folder)."""
    from lfo.core.actions import parse_action
    from lfo.pipeline.cluster.session import place
    from lfo.utils.atomic import write_json
    from lfo.utils.seeding import seed_everything, set_threads

    events = cfg.pipeline == "events"
    write_text(work / "config.yaml", OmegaConf.to_yaml(cfg, resolve=True))
    seed_everything(cfg.seed)
    set_threads(cfg.threads)
    t0 = time.perf_counter()
    summary: dict = {"task": name, "seed": cfg.seed, "artifacts": str(out)}
    if place() is not None:  # a Ray job of a sweep: where it ran
        summary["ray"] = place()

    if events:
        from lfo.pipeline.stages.events import run_events_stage

        if not cfg.data:
            raise InputError("pipeline=events needs data=DIR (e.g. data=../shared/data/ecat_learning)")
        summary["events"] = run_events_stage(Path(cfg.data), OmegaConf.to_object(cfg.events), work, cfg.seed,
                                             ray_config=OmegaConf.to_object(cfg.ray))
        summary["events"]["out"] = str(out)
    else:
        action = parse_action(cfg.task.action)
        data_path, captures = load_demonstrations(cfg.data, cfg.seed)
        summary["data"] = {"path": str(data_path), "demonstrations": len(captures.demos)}
        if cfg.stage in ("models", "all"):
            from lfo.pipeline.stages.models import run_models_stage

            summary["models"] = run_models_stage(captures.demos, action, cfg.features, OmegaConf.to_object(cfg.model),
                                                 work, cfg.seed, generalisation=OmegaConf.to_object(cfg.generalisation),
                                                 data_path=data_path)
        if cfg.stage in ("agents", "all"):
            from lfo.models.progress import ProgressModel
            from lfo.pipeline.stages.agents import run_agents_stage

            model_dir = work / "progress"
            if not (model_dir / "model.json").exists():
                raise InputError("no trained progress model here; run stage=models (or stage=all) first", out / "progress")
            summary["agents"] = run_agents_stage(
                action, ProgressModel.load(model_dir), OmegaConf.to_object(cfg.agents), work, cfg.seed,
                default_agent=cfg.agent.name, default_params=OmegaConf.to_container(cfg.agent.params, resolve=True),
                demonstrations=captures.demos)
    summary["seconds"] = round(time.perf_counter() - t0, 2)
    write_json(work / "summary.json", jsonable(summary))
    return summary


def headline(stage: dict) -> dict:
    """A stage's headline figures: its own ``headline``, else its ``targets`` (value, target, met)."""
    if stage.get("headline"):
        return stage["headline"]
    out = {}
    for key, t in (stage.get("targets") or {}).items():
        if isinstance(t, dict) and "value" in t:
            out[f"{key} (target {t.get('target')})"] = f"{t['value']:.3g} {'met' if t.get('met') else 'NOT met'}"
    return out


def print_summary(summary: dict) -> None:
    """The closing table a user reads: the headline figure of each stage."""
    rows = [("task", summary["task"]), ("artifacts", summary["artifacts"])]
    if "data" in summary:
        rows.append(("demonstrations", summary["data"]["demonstrations"]))
    for stage in ("models", "agents", "events"):
        for key, value in headline(summary.get(stage) or {}).items():
            rows.append((f"{stage}: {key}", value))
    grades = (summary.get("models") or {}).get("grades") or {}
    if isinstance(grades.get(summary["task"]), dict):
        g = grades[summary["task"]]
        rows.append(("models: ρ vs people's grades", f"{g['spearman']:.2f} (95 % CI {g['ci95'][0]:.2f}–{g['ci95'][1]:.2f}; "
                                                     f"n {g['n']}; the raters agree at {g['raters']:.2f})"))
    rows.append(("seconds", summary["seconds"]))
    width = max(len(str(k)) for k, _ in rows)
    print("\n".join(f"{str(k):<{width}}  {v}" for k, v in rows))
    general = (summary.get("models") or {}).get("generalisation")
    if general:
        from lfo.evaluate.generalisation import table

        print(f"\nBeyond the performer trained on ({summary['artifacts']}/generalisation.md):\n" + table(general))
