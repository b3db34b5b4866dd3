#!/usr/bin/env python
"""Qualitative vs quantitative vs both: the same held-out metrics for each feature set.

``python scripts/feature_sets.py [--data DIR] [--out DIR] [--seed 0] [--sets qual,quant,both] [--as-cut]``

For each feature set it runs the models stage (:func:`lfo.pipeline.stages.models.run_models_stage`)
with ``all_actions`` (five progress models + the classifier) on the real captures
(default ../shared/data/ecat, split by demonstration, 25% held out per action) and prints one
markdown table: per action the median Spearman rho, the fraction of own-action demos with
final progress >= 0.8, ROC AUC vs other actions and vs time-reversed demos, then classifier
accuracy and training time. "final >= 0.8" and the accuracy are also given over only the
held-out demonstrations that the project's rule grades 1 for their own action, and the misses
are listed one by one with that grade. Also writes ``<out>/feature_sets.json`` and
``<out>/feature_sets.md``.
``--as-cut`` reads the captures without holding the next take in the margin after each span
(``load_captures(..., hold_next_take=False)``: the figures before that fix).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import torch

REPO = Path(__file__).resolve().parents[1]


def _fmt(v, spec: str) -> str:
    return "-" if v is None else format(v, spec)


def table(results: dict) -> str:
    """One markdown table: a row per (feature set, action) plus the classifier columns.

    "rule 1" = only the held-out demonstrations that the project's rule grades 1 for their own
    action (the capture shows the action in full)."""
    lines = ["| features | action | median rho | final >= 0.8 | final >= 0.8 (rule 1) | AUC vs other | AUC vs reversed "
             "| train s | classifier acc | classifier acc (rule 1) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for fs, m in results.items():
        c = m["classifier"]
        for a, p in m["progress"].items():
            lines.append(f"| {fs} | {a} | {p['spearman_median']:.3f} | {p['final_ge_0.8_fraction']:.2f} | "
                         f"{_fmt(p.get('final_ge_0.8_fraction_rule_1'), '.2f')} | "
                         f"{p['auc_other']:.3f} | {p['auc_reversed']:.3f} | {p['train_seconds']:.0f} | "
                         f"{c['accuracy']:.3f} | {_fmt(c.get('accuracy_rule_1'), '.3f')} |")
    return "\n".join(lines)


def misses(results: dict) -> str:
    """The held-out demonstrations behind the shortfalls: own-action finals below 0.8 and the
    classifier's errors, each with the rule's grade of the capture for its own action."""
    lines = []
    for fs, m in results.items():
        for a, p in m["progress"].items():
            for i, f, g in zip(p["own_ids"], p["final_own"], p["own_rule_grades"]):
                if f < 0.8:
                    lines.append(f"- {fs} {a}: `{i}` final {f:.2f} (rule {g:g})")
        for e in m["classifier"]["errors"]:
            lines.append(f"- {fs} classifier: `{e['id']}` {e['true']} -> {e['predicted']} "
                         f"(p {e['probability']:.2f}, rule {e['rule_grade']:g})")
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default=str(REPO.parent / "shared" / "data" / "ecat"))
    ap.add_argument("--out", default="feature_sets_out")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--sets", default="qual,quant,both")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--as-cut", action="store_true", help="do not hold the next take after each span")
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    from lfo.capture.demos import load_captures
    from lfo.pipeline.commands import model_settings
    from lfo.pipeline.stages.models import run_models_stage
    from lfo.utils import atomic

    demos = load_captures(args.data, margin=15, hold_next_take=not args.as_cut).demos
    cfg = model_settings(["model.all_actions=true", "model.plots=false"])
    out = Path(args.out)
    results = {}
    for fs in args.sets.split(","):
        t0 = time.perf_counter()
        results[fs] = run_models_stage(demos, "around", fs, cfg, out / fs, args.seed, progress_bar=False)
        print(f"{fs}: {time.perf_counter() - t0:.0f} s", file=sys.stderr)
    md = table(results) + "\n\nHeld-out misses:\n\n" + misses(results)
    atomic.write_json(out / "feature_sets.json", {fs: {"progress": {a: {k: p[k] for k in (
        "spearman_median", "final_ge_0.8_fraction", "final_ge_0.8_fraction_rule_1", "own_ids", "own_rule_grades",
        "final_own", "auc_other", "auc_reversed", "train_seconds", "epochs")}
        for a, p in m["progress"].items()}, "classifier": m["classifier"], "progress_matrix": m["progress_matrix"]}
        for fs, m in results.items()})
    atomic.write_text(out / "feature_sets.md", md + "\n")
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
