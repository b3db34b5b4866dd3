"""Performing as a library call: an agent performs layouts, planned in 2-D, optionally executed in physics.

``lfo.perform``, ``lfo.render`` and the feedback loop call these; the reward is the learned
progress model of ``<artifacts>/progress`` (its newest version) or the geometric rules.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from tqdm import tqdm

from lfo import agents as agent_registry
from lfo.core import limits
from lfo.core.layouts import load_configs
from lfo.evaluate.rules import RuleProgress
from lfo.sim2d import Sim2D, Table, random_layouts
from lfo.utils.errors import InputError


def load_progress(action: str, artifacts: Path, reward: str = "model", version: str | None = None):
    """The reward: the learned model under ``artifacts/progress`` (newest version, or ``version``) or RuleProgress."""
    if reward == "rules":
        return RuleProgress(action)
    if reward != "model":
        raise InputError(f"reward={reward!r}: expected 'model' (the learned progress function) or 'rules'")
    folder = artifacts / "progress"
    if not folder.is_dir():
        raise InputError(f"no trained progress model for {action!r} at {folder}; run "
                         f"`python -m lfo.train task={action}` first (or pass reward=rules)")
    from lfo.models.persistence import version_dir
    from lfo.models.progress import ProgressModel

    model = ProgressModel.load(version_dir(folder, version))
    if model.action != action:
        raise InputError(f"{folder}: model is for {model.action!r}, not {action!r}")
    return model


def policy_file(policies: Path | None, agent_name: str) -> Path:
    """The saved policy a policy agent performs with; InputError saying how to train one if there is none."""
    saved = Path(policies) / f"{agent_name}.pt" if policies is not None else None
    if saved is None or not saved.is_file():
        raise InputError(f"no trained policy for agent {agent_name!r} at {saved or 'no policies folder'}; train it first: "
                         f"`python -m lfo.train task=<action> agents.agents=[{agent_name}]`")
    return saved


def perform_layouts(action: str, agent_name: str, agent_params: dict, layouts, table: Table, model,
                    seed: int = 0, time_budget: float | None = 5.0, speed: float | None = None,
                    policies: Path | None = None, progress_bar: bool = True, physics: bool = False,
                    first: int = 0) -> list:
    """Let one agent perform every layout; return the demonstrations.

    A policy agent acts with its saved policy (``policies/<agent>.pt``, never trained here), all
    layouts at once; with ``physics`` it acts closed-loop in ``lfo/Slide3D-v1``, each move chosen
    from the pose physics reached. A search agent plans each layout in 2-D, layout ``i`` with a
    random stream of its own (seeded by ``seed`` and ``first + i``), so a batch split across Ray
    workers (``first``: the index of this part's first layout) performs as the whole batch does.
    """
    agent = agent_registry.make(agent_name, **agent_params)
    sim = Sim2D(table, speed=speed or getattr(model, "speed", None))
    if agent.learns:
        from lfo.agents.policy import load_saved_policy

        agent = load_saved_policy(agent_name, policy_file(policies, agent_name), agent_params, sim)
        if physics:
            shown = tqdm(layouts, desc=f"perform {action} in 3-D", disable=not progress_bar)
            return [agent.perform_in_physics(layout, model, table, first + i) for i, layout in enumerate(shown)]
        return agent.perform_many(layouts, model, sim, time_budget=time_budget, first=first)
    demos = []
    for i, layout in enumerate(tqdm(layouts, desc=f"perform {action}", disable=not progress_bar or len(layouts) < 5)):
        demos.append(agent.perform(layout, model, sim, np.random.default_rng([seed, first + i]), time_budget=time_budget))
    return demos


def agent_choice(cfg) -> tuple[str, dict]:
    """The agent a command was given (``planner=`` wins over the ``agent`` group) and its params."""
    if cfg.planner:
        return str(cfg.planner), {}
    params = cfg.agent.get("params") or {}
    if not hasattr(params, "items"):
        raise InputError(f"agent.params: expected the agent's settings (a mapping), got {params!r:.40}")
    return str(cfg.agent.name), dict(params)


def read_layouts(cfg):
    """The ``configs=`` file (an :class:`lfo.core.layouts.ConfigSet`, or None for random layouts),
    with ``n=`` and ``speed=`` checked against docs/limits.md: called before any model or agent
    is loaded, so bad layouts are refused in milliseconds."""
    speed = cfg.get("speed")
    if speed is not None:
        limits.number(float(speed), "speed", limits.MIN_SPEED, limits.MAX_SPEED)
    if cfg.get("configs"):
        return load_configs(Path(str(cfg.configs)).expanduser().resolve())
    if not 1 <= int(cfg.n) <= limits.MAX_CONFIGS:
        raise InputError(f"n={cfg.n}: expected 1 to {limits.MAX_CONFIGS} random layouts (docs/limits.md)")
    return None


def layouts_for(cfg, model, configs=None) -> tuple[Table, list]:
    """The table and layouts to perform on: ``configs=FILE`` (or its ConfigSet ``configs``, read by
    :func:`read_layouts`), else ``n`` random ones from ``seed``."""
    cs = configs if configs is not None else read_layouts(cfg)
    if cs is not None:
        return Table(cs.table, cs.block_size), cs.configs
    table = Table(block_size=float(getattr(model, "block_size", Table().block_size)))
    return table, random_layouts(int(cfg.n), int(cfg.seed), table)


def execute_in_physics(demos: list, table: Table, progress_bar: bool = True) -> list:
    """Slide every planned step with the hand in one MuJoCo scene; time counts the physics too."""
    import time

    from lfo.sim3d.physics import execute_demonstration
    from lfo.sim3d.scene import Scene

    scene = Scene.build(table=table.extent, block_size=table.block_size)
    out = []
    for d in tqdm(demos, desc="execute in 3-D", disable=not progress_bar or len(demos) < 5):
        t0 = time.perf_counter()
        d3 = execute_demonstration(d, scene)
        d3.seconds = round((d.seconds or 0.0) + time.perf_counter() - t0, 4)
        out.append(d3)
    return out


def check_engine(cfg) -> str:
    """``engine=`` (local | ray) and ``workers=``, checked before any model is loaded."""
    engine = str(cfg.get("engine", "local"))
    if engine not in ("local", "ray"):
        raise InputError(f"engine={engine}: expected local (this process) or ray (split across Ray workers)")
    if int(cfg.get("workers", 0)) < 0:
        raise InputError(f"workers={cfg.workers}: expected 0 (one per CPU of the cluster) or more")
    if engine == "ray":
        from lfo.pipeline.cluster.session import RayConfig, task_options

        task_options(RayConfig.of(cfg))  # bad resource requests refused here
    return engine

