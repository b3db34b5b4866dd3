"""Benchmark of the policy-gradient agents on trained progress models: training, evaluator, acting, 3-D.

For each action and agent: warm start from the captured takes, train for ``--seconds`` on the
vectorised env with the learned reward, then perform the 30 unseen evaluation layouts of
``lfo.train``'s agents stage (``EVAL_SEED + seed``) and grade them with the project's evaluator.
Acting time is measured twice: per demonstration when all layouts are performed at once (how
``lfo.train`` and ``lfo.perform`` act), and for one layout alone (median of the layouts). With
``--physics K`` the first K layouts are also performed closed-loop in ``lfo/Slide3D-v1``, beside
the 2-D score on the same K. The search agents' acting time is measured on the same layouts.

    .venv/bin/python scripts/policies_bench.py --models /tmp/real --data ../shared/data/ecat \\
        --seconds 150 --out bench/policies

``--models DIR`` holds ``<action>/progress`` (``lfo.train task=<action> data=... stage=models``).
Writes ``policies.json`` and ``policies.md`` in ``--out``, and the policies under
``--out/<action>/policies``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np

from lfo import agents as registry
from lfo.agents.policy import load_saved_policy, save_policy
from lfo.evaluate import report as reports
from lfo.evaluate.rules import evaluate
from lfo.models.progress import ProgressModel
from lfo.pipeline.stages.agents import EVAL_SEED
from lfo.pipeline.train import load_demonstrations
from lfo.sim2d import Sim2D, Table, random_layouts
from lfo.utils import atomic

ACTIONS = ["closer", "away", "next_to", "past", "around"]
POLICY_AGENTS = ["actor_critic_continuous", "actor_critic_discrete", "reinforce_continuous", "reinforce_discrete"]


def bench_one(action: str, name: str, model, demos, sim, layouts, seconds: float, seed: int, out: Path,
              physics: int, reuse: bool = False, params: dict | None = None) -> dict:
    params = dict(params or {})
    saved = out / "policies" / f"{name}.pt"
    if reuse and saved.is_file():  # measure a policy trained by an earlier run (acting, 3-D)
        agent = load_saved_policy(name, saved, {"seed": seed}, sim)
        curve, train_s = [], 0.0
    else:
        agent = registry.make(name, seed=seed, **params)
        t0 = time.perf_counter()
        curve = agent.fit(model, sim, seconds=seconds, demonstrations=demos, tb_dir=out / "tb",
                          checkpoint=out / "policies" / f"{name}.ckpt")
        train_s = time.perf_counter() - t0
        save_policy(agent, out / "policies", name)
    t0 = time.perf_counter()
    performed = agent.perform_many(layouts, model, sim)
    batch_s = (time.perf_counter() - t0) / len(layouts)
    alone = []
    for lay in layouts[:10]:
        t0 = time.perf_counter()
        agent.perform(lay, model, sim, None)
        alone.append(time.perf_counter() - t0)
    figures, _, _ = reports.measure(performed, model, action)
    row = {"action": action, "agent": name, "train_seconds": round(train_s, 1), "updates": len(curve),
           "warm_start": agent.cloned, "evaluator": round(float(figures["evaluator"]), 3),
           "progress": round(float(figures["progress"]), 3), "refused": int(figures["refused"]),
           "act_ms_batched": round(batch_s * 1e3, 2), "act_ms_alone": round(statistics.median(alone) * 1e3, 2),
           "return_first": round(float(np.mean([c["return"] for c in curve[:5]])), 3) if curve else None,
           "return_last": round(float(np.mean([c["return"] for c in curve[-5:]])), 3) if curve else None}
    if physics:
        in3d = [agent.perform_in_physics(lay, model, sim.table, i) for i, lay in enumerate(layouts[:physics])]
        row["evaluator_3d"] = round(float(np.mean([evaluate(d, action) for d in in3d])), 3)
        row["evaluator_2d_same"] = round(float(np.mean([evaluate(d, action) for d in performed[:physics]])), 3)
        row["physics_layouts"] = physics
    return row


def search_timing(action: str, model, sim, layouts, seed: int) -> dict:
    rows = {}
    for name in ("lookahead_continuous", "greedy_continuous"):
        agent = registry.make(name)
        rng = np.random.default_rng(seed)
        performed = [agent.perform(lay, model, sim, rng, time_budget=5.0) for lay in layouts]
        figures, _, _ = reports.measure(performed, model, action)
        rows[name] = {"evaluator": round(float(figures["evaluator"]), 3),
                      "act_ms_alone": round(statistics.median(d.seconds for d in performed) * 1e3, 1)}
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", required=True, type=Path)
    ap.add_argument("--data", required=True)
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--actions", nargs="+", default=ACTIONS)
    ap.add_argument("--agents", nargs="+", default=POLICY_AGENTS)
    ap.add_argument("--seconds", type=float, default=150.0)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--layouts", type=int, default=30)
    ap.add_argument("--physics", type=int, default=0, help="layouts also performed closed-loop in 3-D")
    ap.add_argument("--search", action="store_true", help="time the search agents too")
    ap.add_argument("--reuse", action="store_true", help="load the policies an earlier run saved in --out")
    ap.add_argument("--params", type=json.loads, default={}, help='agent arguments, JSON: \'{"entropy": 0.01}\'')
    args = ap.parse_args()
    import torch

    torch.set_num_threads(1)
    _, captures = load_demonstrations(args.data, args.seed)
    rows, search = [], {}
    for action in args.actions:
        model = ProgressModel.load(args.models / action / "progress")
        sim = Sim2D(Table(block_size=model.block_size), speed=model.speed)
        layouts = random_layouts(args.layouts, EVAL_SEED + args.seed, sim.table)
        for name in args.agents:
            row = bench_one(action, name, model, captures.demos, sim, layouts, args.seconds, args.seed,
                            args.out / action, args.physics, args.reuse, args.params)
            print(json.dumps(row), flush=True)
            rows.append(row)
        if args.search:
            search[action] = search_timing(action, model, sim, layouts, args.seed)
            print(json.dumps({action: search[action]}), flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    stem = "physics" if args.reuse else "policies"
    atomic.write_json(args.out / f"{stem}.json", {"seconds": args.seconds, "seed": args.seed, "rows": rows,
                                                    "search": search})
    lines = ["| action | agent | evaluator | progress | train s | act ms (batched / alone) | return first → last | 3-D / 2-D, same layouts |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        d3 = f"{r['evaluator_3d']:.2f} / {r['evaluator_2d_same']:.2f}" if "evaluator_3d" in r else "—"
        lines.append(f"| {r['action']} | {r['agent']} | {r['evaluator']:.2f} | {r['progress']:.2f} | {r['train_seconds']:.0f} "
                     f"| {r['act_ms_batched']:.1f} / {r['act_ms_alone']:.1f} | {r['return_first']} → {r['return_last']} | {d3} |")
    atomic.write_text(args.out / f"{stem}.md", "\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
