"""Agents' evaluator scores with progress models learned from real captures, over several splits.

For each split seed: train the progress model of each action on the training part of
``--data`` (split by demonstration, as ``python -m lfo.train stage=models`` does), let each agent
perform ``--layouts`` random layouts from ``--layout-seed`` (none seen in training), and print
one JSON line per (split, training seed, action): held-out model figures, each agent's mean
evaluator score and median seconds per demonstration, and the score with ``RuleProgress`` as
the reward. The training seed is the split seed plus each of ``--seed-offsets`` (0: the seed
``python -m lfo.train`` uses), so the spread between trainings of the same split shows too.

    python scripts/learned_agents.py --data ../shared/data/ecat --actions closer,past --splits 0,1,2 --seed-offsets 0,50
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=str(ROOT.parent / "shared" / "data" / "ecat"))
    ap.add_argument("--actions", default="closer,away,next_to,past,around")
    ap.add_argument("--splits", default="0,1,2")
    ap.add_argument("--seed-offsets", default="0", help="training seed = split seed + each offset")
    ap.add_argument("--agents", default="lookahead_continuous,greedy_continuous")
    ap.add_argument("--layouts", type=int, default=30)
    ap.add_argument("--layout-seed", type=int, default=11)
    ap.add_argument("--features", default="qual")
    args = ap.parse_args()

    from lfo.utils.seeding import set_threads

    set_threads(1)
    from lfo.capture.demos import load_captures
    from lfo.evaluate.heldout import progress_metrics
    from lfo.evaluate.positives import clean_positives, min_grades
    from lfo.evaluate.rules import RuleProgress, evaluate
    from lfo.models.datasets import split_by_demo
    from lfo.models.progress import train_progress
    from lfo.pipeline.commands import agent_option, model_settings
    from lfo.pipeline.perform import perform_layouts
    from lfo.sim2d import Table, random_layouts

    cfg = model_settings()
    demos = load_captures(args.data).demos
    agent_params = {name: agent_option(name) for name in {*args.agents.split(","), "lookahead_continuous"}}
    runs = [(split, split + int(o)) for o in args.seed_offsets.split(",") for split in (int(s) for s in args.splits.split(","))]
    for split, seed in runs:
        tr, te = split_by_demo(demos, float(cfg.test_fraction), split)
        train, test = [demos[i] for i in tr], [demos[i] for i in te]
        for action in args.actions.split(","):
            own, _ = clean_positives(train, action, min_grades(cfg.clean_positives))
            model, _ = train_progress(own, action, args.features, cfg.network, cfg.training, cfg.augmentation, seed,
                                      float(cfg.val_fraction), None, progress_bar=False)
            m = progress_metrics(model, test)
            table = Table(block_size=model.block_size)
            layouts = random_layouts(args.layouts, args.layout_seed, table)
            row = {"action": action, "split": split, "seed": seed, "rho": round(m["spearman_median"], 3),
                   "final_ge_0.8": round(m["final_ge_0.8_fraction"], 3), "auc_other": round(m["auc_other"], 3)}
            for name in args.agents.split(","):
                done = perform_layouts(action, name, agent_params[name], layouts, table, model, args.layout_seed, 5.0, progress_bar=False)
                row[name] = round(float(np.mean([evaluate(d, action) for d in done])), 3)
                row[f"{name}_seconds"] = round(float(np.median([d.seconds for d in done])), 3)
            done = perform_layouts(action, "lookahead_continuous", agent_params["lookahead_continuous"], layouts, table, RuleProgress(action),
                                   args.layout_seed, 5.0, progress_bar=False)
            row["rules_reward"] = round(float(np.mean([evaluate(d, action) for d in done])), 3)
            print(json.dumps(row), flush=True)


if __name__ == "__main__":
    main()
