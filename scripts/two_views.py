#!/usr/bin/env python
"""Two protocol runs' progress models of an action, combined take by take: each alone, their mean, their larger.

``python scripts/two_views.py --runs A B [--actions away,past] [--seeds 0,1,2,3] [--members K]``

``A`` and ``B`` are ``scripts/generalisation.py --out`` folders of the same split seeds that differ in
an action's feature set (e.g. ``model.features.away=qual_reld model.network.ensemble.away=3`` and the
same with ``qual``: one view each, where the default reads away through both). Every take of the
in-performer (``A``'s held-out split), cross-recording and synthetic-style sets is scored by both
runs' models of the action; printed per action, set and combination: final >= 0.8 over the seeds
and the mean over the seeds of the AUC own vs other. Measures whether two views of a take that
fail on different takes would do better together before a model is built that way
(docs/models-results.md, "Two views"). ``--members K`` (or ``K_A,K_B``) keeps each ensemble's first K members (the
ensemble of K trained from the same seeds: a member's training does not depend on how many follow it),
to measure smaller views, which score faster.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", nargs=2, required=True)
    ap.add_argument("--actions", default="away,past")
    ap.add_argument("--seeds", default="0,1,2,3")
    ap.add_argument("--data", default=str(REPO.parent / "shared" / "data"))
    ap.add_argument("--members", default=None, help="keep each ensemble's first K members: K, or K_A,K_B per run")
    args = ap.parse_args(argv)
    import torch

    from lfo.capture.demos import load_captures
    from lfo.evaluate.heldout import demo_id
    from lfo.evaluate.metrics import auc
    from lfo.models.progress import ProgressEnsemble, ProgressModel
    from lfo.pipeline.stages.models import GeneralisationConfig, saved_progress_dir
    from lfo.synth.default_data import style_demos

    torch.set_num_threads(1)
    runs = [Path(r) for r in args.runs]
    keep = [int(k) for k in str(args.members).split(",")] if args.members else [0, 0]
    keep = keep * 2 if len(keep) == 1 else keep
    ecat = load_captures(Path(args.data) / "ecat").demos
    recordings = load_captures(Path(args.data) / "ecat_learning").demos
    g = GeneralisationConfig()
    totals: dict = {}
    for seed in (int(s) for s in args.seeds.split(",")):
        metrics = runs[0] / f"seed{seed}" / "metrics.json"
        if not metrics.is_file():
            print(f"error: {metrics}: no such file (a scripts/generalisation.py --out folder?)", file=sys.stderr)
            return 2
        held = set(json.loads(metrics.read_text())["split"]["test_demos"])
        sets = {"in-performer": [d for d in ecat if demo_id(d) in held], "cross-recording": recordings,
                "synthetic-style": style_demos(g.styles, g.takes, seed)}
        for action in args.actions.split(","):
            models = [ProgressModel.load(saved_progress_dir(r / f"seed{seed}", action)) for r in runs]
            for m, k in zip(models, keep):
                if k and isinstance(m.net, ProgressEnsemble) and len(m.net.members) > k:
                    m.net = (m.net.members[0] if k == 1 else ProgressEnsemble(list(m.net.members)[:k])).eval()
            for name, demos in sets.items():
                own = [d for d in demos if d.action == action]
                other = [d for d in demos if d.action != action]
                if not own:
                    continue
                f = [m.final_progress(own) for m in models]
                o = [m.final_progress(other) for m in models]
                for label, fo, oo in (("A", f[0], o[0]), ("B", f[1], o[1]), ("mean", (f[0] + f[1]) / 2, (o[0] + o[1]) / 2),
                                      ("larger", np.maximum(*f), np.maximum(*o))):
                    t = totals.setdefault((action, name, label), [0, 0, []])
                    t[0] += int((fo >= 0.8).sum())
                    t[1] += len(fo)
                    t[2].append(auc(fo, oo))
    for (action, name, label), (hits, n, aucs) in totals.items():
        print(f"{action:7s} {name:16s} {label:6s} final>=0.8 {hits / n:.3f} ({hits}/{n})  AUC {np.mean(aucs):.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
