"""Acting with trained policies: median milliseconds per demonstration, beside the search agents.

``python scripts/bench.py policies --models DIR --policies DIR [--action around] [--repeats 5]``:
``--models DIR/<action>/progress`` and ``--policies DIR/<action>/policies/<agent>.pt`` (what
``scripts/policies_bench.py`` or ``lfo.train`` saved). The 30 evaluation layouts of the agents
stage are performed ``--repeats`` times: by each policy all at once (per demonstration = the
batch's time / 30, how ``lfo.train`` and ``lfo.perform`` act) and one layout at a time, and by
greedy and look-ahead search (one at a time, as they always act). Medians and ratios, 1 thread.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

POLICIES = ["actor_critic_continuous", "actor_critic_discrete", "reinforce_continuous", "reinforce_discrete"]


def main(argv: list[str]) -> dict:
    ap = argparse.ArgumentParser(prog="bench.py policies")
    ap.add_argument("--models", required=True, type=Path)
    ap.add_argument("--policies", required=True, type=Path)
    ap.add_argument("--action", default="around")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args(argv)
    import torch

    from lfo import agents as registry
    from lfo.agents.policy import load_saved_policy
    from lfo.models.progress import ProgressModel
    from lfo.pipeline.stages.agents import EVAL_SEED
    from lfo.sim2d import Sim2D, Table, random_layouts

    torch.set_num_threads(1)
    model = ProgressModel.load(args.models / args.action / "progress")
    sim = Sim2D(Table(block_size=model.block_size), speed=model.speed)
    layouts = random_layouts(30, EVAL_SEED, sim.table)
    out: dict = {"action": args.action, "layouts": len(layouts), "repeats": args.repeats, "ms_per_demo": {}}
    for name in POLICIES:
        path = args.policies / args.action / "policies" / f"{name}.pt"
        if not path.is_file():
            continue
        agent = load_saved_policy(name, path, {}, sim)
        batched, alone = [], []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            agent.perform_many(layouts, model, sim)
            batched.append((time.perf_counter() - t0) / len(layouts))
            t0 = time.perf_counter()
            agent.perform(layouts[len(alone) % len(layouts)], model, sim, None)
            alone.append(time.perf_counter() - t0)
        out["ms_per_demo"][name] = {"batched": round(statistics.median(batched) * 1e3, 2),
                                    "alone": round(statistics.median(alone) * 1e3, 2)}
    for name in ("greedy_continuous", "lookahead_continuous"):
        agent, rng = registry.make(name), np.random.default_rng(0)
        secs = [agent.perform(lay, model, sim, rng, time_budget=5.0).seconds for lay in layouts[:10]]
        out["ms_per_demo"][name] = {"alone": round(statistics.median(secs) * 1e3, 1)}
    best = min((v["batched"] for k, v in out["ms_per_demo"].items() if "batched" in v), default=None)
    if best:
        out["lookahead_over_best_policy"] = round(out["ms_per_demo"]["lookahead_continuous"]["alone"] / best, 1)
    return out
