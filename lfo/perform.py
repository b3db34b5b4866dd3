"""``python -m lfo.perform task=around configs=FILE out=DIR [agent=NAME]``: perform an action.

The agent performs the task on each configuration of an ``lfo.configs/1`` file (or on ``n``
random layouts from ``seed``). A search agent plans in the 2-D simulator and, with ``sim=3d``,
each step is then slid by the hand in MuJoCo physics (``to`` = the pose physics reached, ``frames`` =
what the camera saw), with the trained progress function of
``artifacts/<task>/progress`` as its reward (``reward=rules`` uses the geometric
``RuleProgress`` instead), and writes ``DIR/trajectories.json`` (``lfo.trajectory/1``, one per
configuration, each with the wall time it took in ``seconds``).

A policy agent (``agent=actor_critic_continuous`` and the other policy-gradient agents) acts with
the policy ``lfo.train`` saved in ``artifacts/<task>/policies/`` -- it is never trained here; a
clear error says so if there is none -- and with ``sim=3d`` it acts closed-loop in
``lfo/Slide3D-v1``, choosing each move from the pose physics reached.

``engine=ray [workers=N] [ray.address=HOST:PORT]`` splits the layouts across Ray workers
(:mod:`lfo.pipeline.cluster.batch`); the trajectories equal a serial run's.
"""

from __future__ import annotations

from pathlib import Path

from lfo.agents import agent_class
from lfo.core.actions import parse_action
from lfo.core.demonstration import save_trajectories
from lfo.pipeline.artifacts import artifacts_dir
from lfo.pipeline.cluster.session import RayConfig
from lfo.pipeline.commands import run_command
from lfo.pipeline.perform import (
    agent_choice,
    check_engine,
    execute_in_physics,
    layouts_for,
    load_progress,
    perform_layouts,
    policy_file,
    read_layouts,
)
from lfo.utils.errors import InputError


def main(cfg) -> int:
    from lfo.utils.seeding import set_threads

    action = parse_action(cfg.task.action)
    if str(cfg.sim) not in ("2d", "3d"):
        raise InputError(f"sim={cfg.sim}: expected 2d (the 2-D simulator) or 3d (plan in 2-D, execute in MuJoCo)")
    out = Path(str(cfg.out)).expanduser().resolve()
    artifacts = artifacts_dir(cfg.artifacts, cfg.task.name).resolve()
    agent_name, params = agent_choice(cfg)
    configs = read_layouts(cfg)  # bad layouts are refused before torch or the model is loaded
    learns = agent_class(agent_name)[0].learns
    if learns:  # a missing or damaged saved policy is refused before the model is loaded
        from lfo.utils.weights_file import check_weights_file

        check_weights_file(policy_file(artifacts / "policies", agent_name))
    engine = check_engine(cfg)
    set_threads(cfg.get("threads", 1))
    model = load_progress(action, artifacts, str(cfg.reward), cfg.get("version"))
    table, layouts = layouts_for(cfg, model, configs)
    budget = float(cfg.time_budget) if cfg.time_budget else None
    speed = float(cfg.speed) if cfg.speed else None
    in_3d = str(cfg.sim) == "3d"
    if engine == "ray":
        from lfo.pipeline.cluster.batch import perform_on_ray

        demos = perform_on_ray(action, agent_name, params, layouts, table, model, seed=int(cfg.seed),
                               time_budget=budget, speed=speed, policies=artifacts / "policies",
                               physics=learns and in_3d, execute=in_3d and not learns, ray_config=RayConfig.of(cfg),
                               workers=int(cfg.workers))
    else:
        demos = perform_layouts(action, agent_name, params, layouts, table, model, int(cfg.seed), budget, speed,
                                artifacts / "policies", physics=learns and in_3d)
        if in_3d and not learns:
            demos = execute_in_physics(demos, table)
    save_trajectories(out / "trajectories.json", demos)
    print(f"{len(demos)} demonstrations of {action!r} by {agent_name} -> {out / 'trajectories.json'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(run_command("perform", main))
