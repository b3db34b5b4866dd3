#!/usr/bin/env python
"""The generalisation protocol on the real captures: one table, in-performer to synthetic-style.

``python scripts/generalisation.py [--features SET] [--seeds 0,1] [--jobs 2] [--out DIR] [key=value ...]``

For each split seed it runs the models stage (:func:`lfo.pipeline.stages.models.run_models_stage`)
with ``all_actions`` on ``../shared/data/ecat`` (five progress models and the classifier, 25 % of
every action held out) and its generalisation sets: the held-out takes (in-performer), closer's
two sessions held out in turn (cross-session), the 15-class recordings beside the captures
(cross-recording) and the scripted performers of :data:`lfo.synth.performer.STYLES`
(synthetic-style). Overrides are ``lfo.train``'s (``model.network.hidden=32``,
``generalisation.takes=8``). Writes ``<out>/seed<k>/metrics.json`` per seed and
``<out>/generalisation.{json,md}`` with the seeds merged (counts summed, fractions weighted).
Seeds run in ``--jobs`` processes of one torch thread each.

``--agents N``: afterwards the default agent performs every action on N unseen random layouts
(the agents stage's, seed 0) with the first seed's real-data model of that action as its reward,
graded by :mod:`lfo.evaluate.rules`; the share of "next to" endings adjacent and aligned is
reported too (``<out>/agents.json``).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def run_seed(args: tuple) -> dict:
    data, features, overrides, seed, out = args
    import torch
    from omegaconf import OmegaConf

    from lfo.capture.demos import load_captures
    from lfo.pipeline.commands import compose_config
    from lfo.pipeline.stages.models import run_models_stage

    torch.set_num_threads(1)
    cfg = compose_config("train", ["task=around", "model.all_actions=true", "model.plots=false", *overrides])
    demos = load_captures(data).demos
    t0 = time.perf_counter()
    metrics = run_models_stage(demos, "around", features, OmegaConf.to_object(cfg.model), Path(out) / f"seed{seed}",
                               seed, progress_bar=False, generalisation=OmegaConf.to_object(cfg.generalisation),
                               data_path=data)
    print(f"seed {seed}: {time.perf_counter() - t0:.0f} s", file=sys.stderr, flush=True)
    return metrics


def agents_check(out: Path, seed: int, n: int) -> dict:
    """The default agent on ``n`` unseen layouts per action, with this protocol's models as reward."""
    import torch

    from lfo import agents as registry
    from lfo.core.actions import ACTIONS
    from lfo.evaluate.rules import ADJACENT, ALIGNED_DEG, evaluate, measure
    from lfo.models.progress import ProgressModel
    from lfo.pipeline.perform import perform_layouts
    from lfo.pipeline.stages.agents import EVAL_SEED
    from lfo.pipeline.stages.models import saved_progress_dir
    from lfo.sim2d import Table, random_layouts

    torch.set_num_threads(1)
    rows = {}
    for action in ACTIONS:
        base = out / f"seed{seed}"
        model = ProgressModel.load(saved_progress_dir(base, action))
        table = Table(block_size=model.block_size)
        demos = perform_layouts(action, registry.DEFAULT, {}, random_layouts(n, EVAL_SEED + seed, table), table, model,
                                seed=seed, progress_bar=False)
        grades = [evaluate(d, action) for d in demos]
        rows[action] = {"evaluator": sum(grades) / len(grades), "full": sum(g >= 1 for g in grades) / len(grades)}
        if action == "next_to":
            ends = [measure(d.poses(), d.moving, d.block_size) for d in demos]
            rows[action]["adjacent_and_aligned"] = sum(
                e["d1"] <= ADJACENT and e["yaw1_deg"] <= ALIGNED_DEG and not e["overlap_end"] for e in ends) / len(ends)
        print(f"agents {action}: {rows[action]}", file=sys.stderr, flush=True)
    return rows


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default=str(REPO.parent / "shared" / "data" / "ecat"))
    ap.add_argument("--features", default=None, help="the run's feature set (default: lfo.train's)")
    ap.add_argument("--seeds", default="0,1")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="generalisation_out")
    ap.add_argument("--agents", type=int, default=0, help="layouts per action for the default agent (0 = none)")
    ap.add_argument("overrides", nargs="*", help="lfo.train overrides (model.*, generalisation.*)")
    args = ap.parse_args(argv)
    from lfo.evaluate import generalisation as gen
    from lfo.utils import atomic

    if args.features is None:
        from lfo.pipeline.commands import compose_config

        args.features = compose_config("train", ["task=around", *args.overrides]).features
    seeds = [int(s) for s in args.seeds.split(",")]
    jobs = [(args.data, args.features, args.overrides, s, args.out) for s in seeds]
    with ProcessPoolExecutor(max(1, min(args.jobs, len(jobs)))) as pool:
        results = list(pool.map(run_seed, jobs))
    merged = {}
    for name in gen.SETS:
        rows = [r["generalisation"][name] for r in results]
        merged[name] = gen.merge(rows) if all(isinstance(r, dict) for r in rows) else rows[0]
    held = {a: [r["progress"][a]["spearman_median"] for r in results] for a in results[0]["progress"]}
    md = (f"# Generalisation protocol: features {args.features}, seeds {args.seeds}"
          f"{' ' + ' '.join(args.overrides) if args.overrides else ''}\n\nProgress models' feature sets: "
          + ", ".join(f"{a} {p['feature_set']}" for a, p in results[0]["progress"].items()) + "\n\n" + gen.table(merged)
          + "\nIn-performer median rho: " + ", ".join(f"{a} {sum(v) / len(v):.2f}" for a, v in held.items()) + "\n")
    out = Path(args.out)
    atomic.write_json(out / "generalisation.json", {"features": args.features, "seeds": seeds,
                                                     "overrides": args.overrides, "merged": merged,
                                                     "per_seed": [r["generalisation"] for r in results]})
    atomic.write_text(out / "generalisation.md", md)
    if args.agents:
        agents = agents_check(out, seeds[0], args.agents)
        atomic.write_json(out / "agents.json", agents)
        md += "\nDefault agent, " + f"{args.agents} unseen layouts, evaluator: " + ", ".join(
            f"{a} {r['evaluator']:.2f}" for a, r in agents.items())
        md += f"; next to adjacent and aligned {agents['next_to']['adjacent_and_aligned']:.2f}\n"
        atomic.write_text(out / "generalisation.md", md)
    print(md)
    print(json.dumps({"classifier": {k: (v["classifier"]["accuracy"] if isinstance(v, dict) and v["classifier"] else None)
                                     for k, v in merged.items()}}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
