"""``python -m lfo.render task=around n=30 out=clips/ [agent=...] [artifacts=DIR]``: clips for raters.

Each layout is performed by the agent (planned in the 2-D simulator with the progress function
as reward, as ``lfo.perform`` does), the plan is executed step by step in MuJoCo physics
(``sim=3d``: the hand slides the cube; each step's ``to`` is the pose physics reached), and the
result is rendered from the capture's point of view (the Kinect's) as an H.264 MP4, 640 x 480
at 30 fps, with the sentence as a caption and a top-down inset. ``out/manifest.json``
(``lfo.clips/1``) lists every clip with its action, sentence, layout, agent, model version,
final progress, automatic evaluator score and trajectory, for the review app. The manifest is
rewritten (atomically) after every clip, so an interrupted batch still lists what it finished.
``engine=ray [workers=N] [ray.address=HOST:PORT]`` splits the layouts and clips across Ray
workers, each with its own renderer (:mod:`lfo.pipeline.cluster.batch`); the clips and manifest
equal a serial run's.
"""

from __future__ import annotations

import time
from pathlib import Path

from lfo.pipeline.artifacts import artifacts_dir
from lfo.pipeline.commands import run_command
from lfo.utils.errors import InputError


def main(cfg) -> int:
    from lfo.core.actions import parse_action
    from lfo.pipeline.cluster.session import RayConfig
    from lfo.pipeline.perform import (
        agent_choice,
        check_engine,
        layouts_for,
        load_progress,
        perform_layouts,
        read_layouts,
    )
    from lfo.pipeline.render import render_batch

    action = parse_action(cfg.task.action)
    out = Path(str(cfg.out)).expanduser().resolve()
    if out.exists() and not out.is_dir():
        raise InputError("out: expected a folder for the clips", out)
    artifacts = artifacts_dir(cfg.artifacts, cfg.task.name).resolve()
    agent_name, params = agent_choice(cfg)
    for key in ("width", "height"):
        if int(cfg[key]) < 16 or int(cfg[key]) % 2:
            raise InputError(f"{key}={cfg[key]}: expected an even number of pixels >= 16")
    if str(cfg.view) not in ("3d", "topdown") or str(cfg.sim) not in ("3d", "2d"):
        raise InputError(f"view={cfg.view} sim={cfg.sim}: expected view 3d|topdown and sim 3d|2d")
    engine = check_engine(cfg)
    configs = read_layouts(cfg)  # bad layouts are refused before the model is loaded
    model = load_progress(action, artifacts, str(cfg.reward), cfg.get("version"))
    version = str(getattr(model, "version", None) or "rules")
    table, layouts = layouts_for(cfg, model, configs)
    from lfo.sim3d import gl  # a bad MUJOCO_GL fails here, before planning

    budget = float(cfg.time_budget) if cfg.time_budget else None
    speed = float(cfg.speed) if cfg.speed else None
    look = (str(cfg.view), bool(cfg.inset), str(cfg.sim), int(cfg.width), int(cfg.height))
    t0 = time.perf_counter()
    if engine == "ray":
        from lfo.pipeline.cluster.batch import perform_on_ray, render_on_ray

        demos = perform_on_ray(action, agent_name, params, layouts, table, model, seed=int(cfg.seed),
                               time_budget=budget, speed=speed, policies=artifacts / "policies", physics=False,
                               execute=False, ray_config=RayConfig.of(cfg), workers=int(cfg.workers))
        t1 = time.perf_counter()
        clips, backends = render_on_ray(action, out, demos, model, version, *look, captions=bool(cfg.get("caption", True)),
                              ray_config=RayConfig.of(cfg), workers=int(cfg.workers))
    else:
        demos = perform_layouts(action, agent_name, params, layouts, table, model, int(cfg.seed), budget, speed,
                                artifacts / "policies")
        t1 = time.perf_counter()
        clips = render_batch(action, out, demos, model, version, *look, captions=bool(cfg.get("caption", True)))
        backends = [gl.BACKEND]
    t2 = time.perf_counter()
    frames = sum(c.frames for c in clips)
    print(f"{len(clips)} clips ({frames} frames) of {action!r} by {agent_name} -> {out} "
          f"(planning {t1 - t0:.1f} s, physics + rendering {t2 - t1:.1f} s; GL: {', '.join(backends)})")
    return 0


if __name__ == "__main__":
    raise SystemExit(run_command("render", main))
