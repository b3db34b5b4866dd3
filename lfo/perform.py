"""``python -m lfo.perform task=around configs=FILE out=DIR [agent=NAME]``: perform an action.

The agent performs the task on each configuration of an ``lfo.configs/1`` file (or on ``n``
random layouts from ``seed``): it plans in the 2-D simulator and, with ``sim=3d``, each step
is then slid by the hand in MuJoCo physics (``to`` = the pose physics reached, ``frames`` =
what the camera saw), with the trained progress function of
``artifacts/<task>/progress`` as its reward (``reward=rules`` uses the geometric
``RuleProgress`` instead), and writes ``DIR/trajectories.json`` (``lfo.trajectory/1``, one per
configuration, each with the wall time it took in ``seconds``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from tqdm import tqdm

from lfo import agents as agent_registry
from lfo.core.actions import parse_action
from lfo.core.demonstration import save_trajectories
from lfo.core.layouts import load_configs
from lfo.evaluate.rules import RuleProgress
from lfo.sim2d import Sim2D, Table, random_layouts
from lfo.utils.cli import run_command
from lfo.utils.errors import InputError


def load_progress(action: str, artifacts: Path, reward: str = "model"):
    """The reward: the learned model under ``artifacts/progress`` (newest version) or RuleProgress."""
    if reward == "rules":
        return RuleProgress(action)
    if reward != "model":
        raise InputError(f"reward={reward!r}: expected 'model' (the learned progress function) or 'rules'")
    folder = artifacts / "progress"
    if not folder.is_dir():
        raise InputError(f"no trained progress model for {action!r} at {folder}; run "
                         f"`python -m lfo.train task={action}` first (or pass reward=rules)")
    from lfo.models.persistence import latest_model_dir
    from lfo.models.progress import ProgressModel

    model = ProgressModel.load(latest_model_dir(folder))
    if model.action != action:
        raise InputError(f"{folder}: model is for {model.action!r}, not {action!r}")
    return model


def perform_layouts(action: str, agent_name: str, agent_params: dict, layouts, table: Table, model,
                    seed: int = 0, time_budget: float | None = 5.0, speed: float | None = None,
                    policies: Path | None = None, progress_bar: bool = True) -> list:
    """Let one agent perform every layout; return the demonstrations."""
    agent = agent_registry.make(agent_name, **agent_params)
    sim = Sim2D(table, speed=speed or getattr(model, "speed", None))
    if agent.learns:
        from lfo.agents.policy import load_policy

        saved = policies / f"{agent_name}.pt" if policies is not None else None
        if saved is not None and saved.is_file():
            load_policy(agent, saved, model, sim)
        else:
            agent.seed = seed
            agent.fit(model, sim, progress_bar=progress_bar)
    rng = np.random.default_rng(seed)
    demos = []
    for layout in tqdm(layouts, desc=f"perform {action}", disable=not progress_bar or len(layouts) < 5):
        d = agent.perform(layout, model, sim, rng, time_budget=time_budget)
        demos.append(d)
    return demos


def agent_choice(cfg) -> tuple[str, dict]:
    """The agent a command was given (``planner=`` wins over the ``agent`` group) and its params."""
    if cfg.planner:
        return str(cfg.planner), {}
    return str(cfg.agent.name), dict(cfg.agent.get("params") or {})


def layouts_for(cfg, model) -> tuple[Table, list]:
    """The table and layouts to perform on: ``configs=FILE``, else ``n`` random ones from ``seed``."""
    if cfg.configs:
        cs = load_configs(Path(str(cfg.configs)).expanduser().resolve())
        return Table(cs.table, cs.block_size), cs.configs
    if int(cfg.n) < 1:
        raise InputError(f"n={cfg.n}: expected at least one random layout")
    table = Table(block_size=float(getattr(model, "block_size", Table().block_size)))
    return table, random_layouts(int(cfg.n), int(cfg.seed), table)


def execute_in_physics(demos: list, table: Table) -> list:
    """Slide every planned step with the hand in one MuJoCo scene; time counts the physics too."""
    import time

    from lfo.sim3d.physics import execute_demonstration
    from lfo.sim3d.scene import Scene

    scene = Scene.build(table=table.extent, block_size=table.block_size)
    out = []
    for d in tqdm(demos, desc="execute in 3-D", disable=len(demos) < 5):
        t0 = time.perf_counter()
        d3 = execute_demonstration(d, scene)
        d3.seconds = round((d.seconds or 0.0) + time.perf_counter() - t0, 4)
        out.append(d3)
    return out


def main(cfg) -> int:
    from lfo.utils.seeding import set_threads

    set_threads(cfg.get("threads", 1))
    action = parse_action(cfg.task.action)
    if str(cfg.sim) not in ("2d", "3d"):
        raise InputError(f"sim={cfg.sim}: expected 2d (the 2-D simulator) or 3d (plan in 2-D, execute in MuJoCo)")
    out = Path(str(cfg.out)).expanduser().resolve()
    artifacts = Path(str(cfg.artifacts or f"artifacts/{cfg.task.name}")).expanduser().resolve()
    agent_name, params = agent_choice(cfg)
    model = load_progress(action, artifacts, str(cfg.reward))
    table, layouts = layouts_for(cfg, model)
    demos = perform_layouts(action, agent_name, params, layouts, table, model, int(cfg.seed),
                            float(cfg.time_budget) if cfg.time_budget else None,
                            float(cfg.speed) if cfg.speed else None, artifacts / "policies")
    if str(cfg.sim) == "3d":
        demos = execute_in_physics(demos, table)
    save_trajectories(out / "trajectories.json", demos)
    print(f"{len(demos)} demonstrations of {action!r} by {agent_name} -> {out / 'trajectories.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(run_command("perform", main))
