"""Agent and simulator speed: ``python scripts/bench.py agents [--action around] [--n 30] [--artifacts DIR]``.

Median wall time per performed demonstration for greedy search (continuous; target <= 0.2 s)
and look-ahead (continuous; target <= 1 s), with the learned progress model of
``artifacts/<action>/progress`` if present, else ``RuleProgress`` (the result says which),
beside the original's 6-12 s (greedy) and 20-120 s (look-ahead); and the 2-D simulator's
candidate-move checks per second (target >= 50,000).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def _model(action: str, artifacts: Path | None):
    from lfo.evaluate.rules import RuleProgress

    folder = (artifacts or Path("artifacts") / action) / "progress"
    if folder.is_dir():
        from lfo.models.persistence import latest_model_dir
        from lfo.models.progress import ProgressModel

        return ProgressModel.load(latest_model_dir(folder)), f"learned ({folder})"
    return RuleProgress(action), "RuleProgress (no learned model found at " + str(folder) + ")"


def bench_checks(repeats: int = 20, n: int = 10_000) -> float:
    from lfo.sim2d import Sim2D, random_layouts

    sim = Sim2D()
    layout = random_layouts(1, 0)[0]
    rng = np.random.default_rng(0)
    targets = np.column_stack([rng.uniform(-0.7, 0.7, (n, 2)), rng.uniform(-0.78, 0.78, n)])
    sim.check_moves(layout.blocks, 0, targets)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        sim.check_moves(layout.blocks, 0, targets)
        times.append(time.perf_counter() - t0)
    return n / float(np.median(times))


def main(argv: list[str]) -> dict:
    import torch

    from lfo import agents
    from lfo.sim2d import Sim2D, Table, random_layouts

    p = argparse.ArgumentParser(prog="bench.py agents")
    p.add_argument("--action", default="around")
    p.add_argument("--n", type=int, default=30)
    p.add_argument("--artifacts", type=Path, default=None)
    p.add_argument("--threads", type=int, default=1, help="torch threads (1: extra threads contend on a loaded machine)")
    args = p.parse_args(argv)
    torch.set_num_threads(args.threads)
    model, which = _model(args.action, args.artifacts)
    sim = Sim2D(Table(block_size=float(getattr(model, "block_size", Table().block_size))),
                speed=getattr(model, "speed", None))
    layouts = random_layouts(args.n, 4242, sim.table)
    out = {"action": args.action, "progress_model": which, "layouts": args.n, "speed_m_s": sim.speed,
           "threads": args.threads, "load_average": list(os.getloadavg())}
    from lfo.evaluate.rules import evaluate
    from lfo.pipeline.commands import agent_option

    for name, target in (("greedy_continuous", 0.2), ("lookahead_continuous", 1.0)):
        # The settings python -m lfo.train and lfo.perform use (tasks/agent/<name>.yaml).
        params = agent_option(name)
        agent = agents.make(name, **params)
        rng = np.random.default_rng(0)
        agent.perform(layouts[0], model, sim, rng)  # warm-up
        done = [agent.perform(lay, model, sim, rng) for lay in layouts]
        secs = [d.seconds for d in done]
        out[name] = {"median_s": round(float(np.median(secs)), 4), "p90_s": round(float(np.quantile(secs, 0.9)), 4),
                     "target_s": target, "meets_target": bool(np.median(secs) <= target), "params": params,
                     "evaluator_mean": round(float(np.mean([evaluate(d, args.action) for d in done])), 3)}
    out["original_s"] = {"greedy": "6-12", "lookahead": "20-120"}
    rate = bench_checks()
    out["sim2d_checks_per_s"] = {"median": round(rate), "target": 50_000, "meets_target": bool(rate >= 50_000)}
    return out
