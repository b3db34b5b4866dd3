"""Benchmarks of the 3-D scene: ``python scripts/bench.py sim3d [--clips 30] [--agreement 30] [--rgbd 2]``.

- ``physics``: simulated seconds per wall second for plans slid by the hand (target >= 50x);
  also the bare ``mj_step`` rate with a cube gripped.
- ``render``: 640 x 480 colour frames per second with the current MUJOCO_GL backend (target
  >= 15 with OSMesa).
- ``clips``: a batch of N clips (greedy agent, rule progress, "around") planned, executed in
  physics and rendered end to end, with a progress bar; total time.
- ``agreement``: N layouts per action planned in 2-D (greedy, rule progress) and executed in
  3-D: final moving-cube pose error and automatic evaluator scores in both.
- ``rgbd``: a rendered synthetic session (K performances of "past") read back by lfo.capture:
  share of marker-visible frames within 1 cm / 3 degrees of the truth.

Medians over repeats; every figure names the backend it was measured with.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import tempfile
import time
from pathlib import Path

import numpy as np


def bench_physics(repeats: int = 5) -> dict:
    from lfo.core.demonstration import Step
    from lfo.sim3d.physics import execute_plan
    from lfo.sim3d.scene import Scene

    scene = Scene.build()
    steps = [Step(0, (0.1, 0.35, 0.5)), Step(0, (-0.4, 0.3, -0.2)), Step(0, (-0.5, -0.4, 0.1)), Step(0, (0.3, -0.3, 0.0))]
    ratios = []
    for _ in range(repeats):
        t = time.perf_counter()
        execute_plan(scene, [[0.3, -0.2, 0.3], [-0.1, 0.0, 0.0]], steps)
        ratios.append(scene.data.time / (time.perf_counter() - t))
    scene.reset([[0.2, 0.1, 0.3], [-0.3, -0.1, -0.5]])
    scene.set_hand_target(0.2, 0.1, 0.1664, 0.0)
    scene.step(100)
    scene.grip(0)
    scene.set_hand_target(0.4, 0.1, 0.1664, 0.2)
    n = 5000
    t = time.perf_counter()
    scene.step(n)
    raw = n * scene.model.opt.timestep / (time.perf_counter() - t)
    return {"realtime_x_hand_plans": round(float(np.median(ratios)), 1), "realtime_x_mj_step": round(raw, 1),
            "timestep_s": float(scene.model.opt.timestep), "target_x": 50}


def bench_render(frames: int = 40) -> dict:
    from lfo.sim3d.render import Renderer
    from lfo.sim3d.scene import Scene

    scene = Scene.build()
    scene.reset([[0.2, 0.1, 0.3], [-0.3, -0.1, -0.5]])
    times = []
    with Renderer(scene) as r:
        r.rgb()
        for _ in range(frames):
            t = time.perf_counter()
            r.rgb()
            times.append(time.perf_counter() - t)
        depth_t = []
        for _ in range(10):
            t = time.perf_counter()
            r.depth()
            depth_t.append(time.perf_counter() - t)
        shadows = r.shadows
    return {"backend": os.environ.get("MUJOCO_GL"), "fps_640x480": round(1 / float(np.median(times)), 1),
            "depth_fps_640x480": round(1 / float(np.median(depth_t)), 1), "shadows": shadows, "target_fps": 15}


def bench_clips(n: int, out: Path) -> dict:
    from lfo.agents import make
    from lfo.evaluate.rules import RuleProgress
    from lfo.pipeline.render import render_batch
    from lfo.sim2d import Sim2D, Table, random_layouts

    model, sim = RuleProgress("around"), Sim2D(Table())
    agent, rng = make("greedy_continuous"), np.random.default_rng(0)
    t0 = time.perf_counter()
    demos = [agent.perform(layout, model, sim, rng) for layout in random_layouts(n, 0)]
    t1 = time.perf_counter()
    clips = render_batch("around", out, demos, model, "rules")
    t2 = time.perf_counter()
    frames = sum(c.frames for c in clips)
    return {"clips": n, "frames": frames, "planning_s": round(t1 - t0, 1), "physics_render_encode_s": round(t2 - t1, 1),
            "total_s": round(t2 - t0, 1), "frames_per_s": round(frames / (t2 - t1), 1),
            "mean_evaluator": round(float(np.mean([c.evaluator for c in clips])), 3)}


def bench_agreement(n: int) -> dict:
    from lfo.agents import make
    from lfo.core.actions import ACTIONS
    from lfo.core.angles import wrap_quarter
    from lfo.evaluate.rules import RuleProgress, evaluate
    from lfo.sim2d import Sim2D, Table, random_layouts
    from lfo.sim3d.physics import execute_demonstration
    from lfo.sim3d.scene import Scene

    sim, scene = Sim2D(Table()), Scene.build()
    out = {}
    for action in ACTIONS:
        agent, rng = make("greedy_continuous"), np.random.default_rng(1)
        pos, yaw, e2, e3, steps = [], [], [], [], 0
        t = time.perf_counter()
        for layout in random_layouts(n, 1):
            d2 = agent.perform(layout, RuleProgress(action), sim, rng)
            d3 = execute_demonstration(d2, scene)
            p2, p3 = d2.poses()[-1][d2.moving], d3.frames[-1][d3.moving]
            pos.append(float(np.hypot(*(p2[:2] - p3[:2]))))
            yaw.append(abs(math.degrees(float(wrap_quarter(p2[2] - p3[2])))))
            e2.append(evaluate(d2, action))
            e3.append(evaluate(d3, action))
            steps += sum(s.ok for s in d2.steps)
        pos_a, yaw_a = np.array(pos), np.array(yaw)
        out[action] = {
            "layouts": n, "steps": steps, "pos_err_mm_median": round(1000 * float(np.median(pos_a)), 2),
            "pos_err_mm_max": round(1000 * float(pos_a.max()), 2), "yaw_err_deg_max": round(float(yaw_a.max()), 3),
            "within_1cm_3deg": float(np.mean((pos_a < 0.01) & (yaw_a < 3))),
            "evaluator_2d": round(float(np.mean(e2)), 3), "evaluator_3d": round(float(np.mean(e3)), 3),
            "evaluator_abs_diff_mean": round(float(np.mean(np.abs(np.array(e2) - np.array(e3)))), 3),
            "seconds_3d": round(time.perf_counter() - t, 1),
        }
    return out


def bench_rgbd(performances: int, out: Path) -> dict:
    from lfo.capture.demos import load_captures
    from lfo.capture.ecat import read_session
    from lfo.synth.sessions import compare_to_truth, generate_dataset

    t = time.perf_counter()
    [path] = generate_dataset(out, n_per_action=performances, seed=0, mode="rendered", actions=["past"])
    seconds = time.perf_counter() - t
    truth = json.loads((path.parent / "truth.json").read_text())
    session, result = read_session(path), load_captures(path)
    rt = compare_to_truth(result.demos, out)
    pos_a, yaw_a = rt.position, np.degrees(rt.yaw)
    anns_ok = [(a.id, a.start, a.end, a.text.strip()) for a in session.annotations] == \
        [(a["id"], a["start"], a["end"], a["text"].strip()) for a in truth["annotations"]]
    return {"frames_rendered": int(truth["length"]), "seconds": round(seconds, 1),
            "frames_per_s": round(truth["length"] / seconds, 2), "block_frames_compared": int(len(pos_a)),
            "within_1cm_3deg": round(float(np.mean((pos_a < 0.01) & (yaw_a < 3))), 4),
            "pos_err_mm_median": round(1000 * float(np.median(pos_a)), 2),
            "pos_err_mm_p95": round(1000 * float(np.percentile(pos_a, 95)), 2),
            "yaw_err_deg_p95": round(float(np.percentile(yaw_a, 95)), 3),
            "faces_rejected": int(result.reports[0].faces_rejected), "annotations_preserved": bool(anns_ok)}


def main(argv: list[str]) -> dict:
    p = argparse.ArgumentParser(prog="bench.py sim3d", description=__doc__.splitlines()[0])
    p.add_argument("--clips", type=int, default=30, help="clips in the batch (0: skip)")
    p.add_argument("--agreement", type=int, default=30, help="layouts per action for 2-D/3-D agreement (0: skip)")
    p.add_argument("--rgbd", type=int, default=2, help="performances in the rendered RGB-D session (0: skip)")
    p.add_argument("--out", default=None, help="keep the clips/sessions here (default: a temporary folder)")
    args = p.parse_args(argv)
    from lfo.sim3d import gl

    result: dict = {"backend": gl.BACKEND, "physics": bench_physics(), "render": bench_render()}
    with tempfile.TemporaryDirectory() as tmp:
        root = Path(args.out) if args.out else Path(tmp)
        if args.agreement:
            result["agreement"] = bench_agreement(args.agreement)
        if args.rgbd:
            result["rgbd"] = bench_rgbd(args.rgbd, root / "rgbd")
        if args.clips:
            result["clips"] = bench_clips(args.clips, root / "clips")
    return result
