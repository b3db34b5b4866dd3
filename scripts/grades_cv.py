#!/usr/bin/env python
"""Cross-validation of the grade update on an ``lfo.ratings/1`` file: before and after feedback.

``python scripts/grades_cv.py --artifacts DIR [--ratings ../shared/data/human_grades/ratings.json]
[--data ../shared/data/ecat] [--folds 5] [--seeds 0,1] [--version v1] [--out DIR] [--epochs 8 ...]
[--guard 0.02] [--guard-styles 0] [--guard-watch 4] [--recordings ../shared/data/ecat_learning] [--styles 4]``

For each action, its rated demonstrations are split by demonstration into ``--folds`` folds
(shuffled per seed). For each fold the action's model (``DIR/<action>/progress``, or in one
models-stage folder such as ``scripts/generalisation.py``'s ``seed0/`` its ``others/<action>/progress``;
version ``--version``, default the newest) is fine-tuned on the other folds' grades exactly as
``lfo.feedback ratings=`` does (:func:`lfo.models.update.fine_tune_with_grades`, replaying the
training captures ``--data``), and the held-out fold's final progress is read before and after.
The held-out predictions of all folds make one table per seed (per action and pooled: Spearman
with a bootstrap 95 % interval, Kendall's tau, the success-failure gap, the raters' own
Spearman); the seeds' tables are averaged. What the update costs the captures is measured on
the held-out takes and on the generalisation table's larger sets (the 15-class recordings and
the scripted styles), where one take is a smaller step. Writes ``<out>/grades_cv.{json,md}``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))  # noqa: E402  (run from anywhere, without installing)

ACTIONS = ("closer", "away", "next_to", "past", "around")


#: The generalisation table's figures whose change after the update is reported.
SET_FIGURES = ("final_ge_0.8", "final_ge_0.8_rule_1", "auc_other")


def set_figures(model, sets: dict) -> dict:
    """The model's generalisation-table figures (:func:`lfo.evaluate.generalisation.figures` for its
    action: "final >= 0.8", on all its takes and on those its rule grades 1, AUC vs the other actions,
    and the takes counted) on each named set of takes that holds takes of its action."""
    from lfo.evaluate import generalisation as gen

    out = {}
    for name, demos in sets.items():
        f = gen.figures({model.action: model}, None, demos)["actions"].get(model.action)
        if f:
            out[name] = f
    return out


def held_out(ratings, model_dir, replay, takes, folds: int, seed: int, settings: dict,
             sets: dict | None = None) -> tuple[list, list, list, list, list, dict]:
    """Rows (before, after) of every rating, each predicted by the fold that held it out, the
    change of the held-out takes' figures per fold (what the update made the model forget), the
    share of each fold's update the forgetting guard let through, the change of the
    generalisation table's figures on ``sets`` per fold, and the figures before the update."""
    from lfo.evaluate.grades import rating_rows as rows
    from lfo.models.progress import ProgressModel
    from lfo.pipeline.grades_feedback import graded, guarded_update, held_out_figures

    order = np.random.default_rng(seed).permutation(len(ratings))
    before, after, drift, shares = [None] * len(ratings), [None] * len(ratings), [], []
    base = held_out_figures(ProgressModel.load(model_dir), takes)
    base_sets = set_figures(ProgressModel.load(model_dir), sets or {})
    set_drift = []
    for k, test in enumerate(np.array_split(order, folds)):
        train = [ratings[i] for i in order if i not in set(test.tolist())]
        held = [ratings[i] for i in test]
        model = ProgressModel.load(model_dir)
        p0 = model.final_progress([r.demo for r in held])
        hist = guarded_update(model, graded(train), replay, seed=seed * 100 + k, **settings)
        shares.append((hist.get("guard") or {}).get("share", 1.0))
        p1 = model.final_progress([r.demo for r in held])
        for i, r0, r1 in zip(test, rows(held, p0), rows(held, p1)):
            before[i], after[i] = r0, r1
        now = held_out_figures(model, takes)
        if base and now:
            drift.append({key: now[key] - base[key] for key in base if key in now})
        now_sets = set_figures(model, sets or {})
        set_drift.append({n: {k: now_sets[n][k] - f[k] for k in SET_FIGURES
                              if f[k] is not None and now_sets[n][k] is not None}
                          for n, f in base_sets.items()})
    return before, after, drift, shares, set_drift, base_sets


def mean_tables(tables: list[dict]) -> dict:
    """The seeds' tables averaged figure by figure (intervals too)."""
    out = {}
    for name in tables[0]:
        figs = [t[name] for t in tables]
        out[name] = {k: (figs[0][k] if k == "n" else
                         [float(np.mean([f[k][j] for f in figs])) for j in range(2)] if k == "ci95" else
                         float(np.mean([f[k] for f in figs]))) for k in figs[0]}
    return out


def model_folders(artifacts: Path, action: str) -> tuple[Path, Path]:
    """(the action's progress-model folder, the folder whose ``metrics.json`` holds its split):
    ``artifacts/<action>/`` as ``lfo.train`` writes it per task, or else one models-stage folder
    holding every action (``scripts/generalisation.py``'s ``seed<k>/``, ``lfo.train
    model.all_actions=true``): ``others/<action>/progress``, or ``progress`` where it is its task."""
    from lfo.core.limits import read_json
    from lfo.pipeline.stages.models import progress_dir

    own = artifacts / action
    metrics = artifacts / "metrics.json"
    if (own / "progress").is_dir() or not metrics.is_file():
        return own / "progress", own
    return progress_dir(artifacts, action, read_json(metrics).get("action")), artifacts


def success_knot(ap: argparse.ArgumentParser, text: str | None, full_at: float) -> tuple[float, float] | None:
    """``--success GRADE,PROGRESS`` checked as lfo.feedback's ``success=`` is, or None."""
    from lfo.models.update import checked_knot

    if not text:
        return None
    try:
        return checked_knot(text.split(","), full_at)
    except ValueError as e:
        ap.error(f"--success {text!r}: {e}")


def main(argv: list[str]) -> dict:
    ap = argparse.ArgumentParser(prog="grades_cv.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("--artifacts", required=True,
                    help="folder with <action>/progress models (lfo.train's artifacts/), or one models-stage "
                         "folder with every action's (generalisation.py's seed<k>/)")
    ap.add_argument("--ratings", default=str(REPO.parent / "shared/data/human_grades/ratings.json"))
    ap.add_argument("--data", default=str(REPO.parent / "shared/data/ecat"), help="the captures to replay")
    ap.add_argument("--folds", type=int, default=5)
    ap.add_argument("--seeds", default="0,1")
    ap.add_argument("--version", default=None, help="the model version to start from (default: the newest)")
    ap.add_argument("--actions", default=",".join(ACTIONS))
    ap.add_argument("--epochs", type=int, default=None)
    ap.add_argument("--lr", type=float, default=None)
    ap.add_argument("--rank-weight", type=float, default=None)
    ap.add_argument("--point-weight", type=float, default=None)
    ap.add_argument("--full-at", type=float, default=None, help="mean grade whose final-progress target is 1")
    ap.add_argument("--success", default=None,
                    help="GRADE,PROGRESS: the knot of the grade-to-level map (e.g. 7,0.8; default linear)")
    ap.add_argument("--recordings", default=str(REPO.parent / "shared/data/ecat_learning"),
                    help="the 15-class recordings (cross-recording set of the generalisation table; '' = none)")
    ap.add_argument("--styles", type=int, default=4, help="synthetic-style takes per action and style (0 = none)")
    ap.add_argument("--guard", type=float, default=None,
                    help="the forgetting guard's largest drop (default 0.02; -1 = no guard)")
    ap.add_argument("--guard-styles", type=int, default=0,
                    help="scripted-style takes per action and style the guard also watches, under its own "
                         "seed (default 0: the replayed captures only)")
    ap.add_argument("--guard-figures", default=None,
                    help="comma-separated figures the guard holds on the replayed captures (default: "
                         "final_ge_0.8_fraction,auc_other,auc_reversed)")
    ap.add_argument("--guard-watch", type=int, default=None,
                    help="every K-th training take of each action kept out of the replay for the guard to "
                         "watch (default: lfo.pipeline.grades_feedback.GUARD_WATCH; 0 = replay them all)")
    ap.add_argument("--out", default="grades_cv")
    args = ap.parse_args(argv)

    import torch

    from lfo.core.ratings import load_ratings
    from lfo.evaluate.grades import markdown, table
    from lfo.models.persistence import version_dir
    from lfo.pipeline import grades_feedback as gf
    from lfo.pipeline.train import load_demonstrations
    from lfo.utils.atomic import write_json, write_text

    torch.set_num_threads(1)
    settings = {"epochs": args.epochs or gf.EPOCHS, "lr": args.lr or gf.LR,
                "rank_weight": gf.RANK_WEIGHT if args.rank_weight is None else args.rank_weight,
                "point_weight": gf.POINT_WEIGHT if args.point_weight is None else args.point_weight,
                "full_at": args.full_at or gf.FULL_AT,
                "success": success_knot(ap, args.success, args.full_at or gf.FULL_AT),
                "guard": gf.GUARD if args.guard is None else (None if args.guard < 0 else args.guard),
                "watch_every": gf.GUARD_WATCH if args.guard_watch is None else args.guard_watch}
    try:
        settings["watch_every"] = gf.checked_watch(settings["watch_every"])
    except ValueError as e:
        ap.error(f"--guard-watch {e}")
    if args.guard_figures:
        try:
            settings["figures"] = gf.checked_figures(f.strip() for f in args.guard_figures.split(","))
        except ValueError as e:
            ap.error(f"--guard-figures: {e}")
    ratings = load_ratings(args.ratings)
    captures = load_demonstrations(args.data, 0)[1].demos
    sets = {}
    if args.recordings and Path(args.recordings).exists():
        from lfo.capture.demos import load_captures

        sets["cross-recording"] = load_captures(args.recordings).demos
    if args.styles > 0:
        from lfo.synth.default_data import style_demos
        from lfo.synth.performer import STYLES

        sets["synthetic-style"] = style_demos(sorted(STYLES), args.styles, 0)
    watched = args.guard_styles > 0 and settings["guard"] is not None
    settings["styles"] = gf.guard_styles(args.guard_styles) if watched else []
    seeds = [int(s) for s in args.seeds.split(",")]
    actions = [a.strip() for a in args.actions.split(",")]
    t0 = time.perf_counter()
    befores, afters, drifts, shares = [], [], {a: [] for a in actions}, {a: [] for a in actions}
    set_drifts: dict = {a: [] for a in actions}
    set_takes: dict = {}  # action -> set -> [its takes, those its rule grades 1]
    for seed in seeds:
        rb, ra = [], []
        for action in actions:
            progress, split = model_folders(Path(args.artifacts), action)
            model_dir = version_dir(progress, args.version)
            replay, takes = gf.split_replay(split, captures)
            b, a, drift, share, set_drift, base_sets = held_out(ratings.of(action), model_dir, replay, takes,
                                                                args.folds, seed, settings, sets)
            set_takes[action] = {n: [f["n_own"], f["n_own_rule_1"]] for n, f in base_sets.items()}
            shares[action] += share
            set_drifts[action] += set_drift
            rb += b
            ra += a
            drifts[action] += drift
            print(f"seed {seed} {action}: done ({time.perf_counter() - t0:.0f} s)", file=sys.stderr, flush=True)
        befores.append(table(rb, seed))
        afters.append(table(ra, seed))
    result = {"format": "lfo.grades-cv/1", "ratings": str(Path(args.ratings).resolve()), "folds": args.folds,
              "seeds": seeds, "settings": {**settings, "styles": len(settings["styles"])},
              "before": mean_tables(befores), "after": mean_tables(afters),
              "per_seed": {"before": befores, "after": afters},
              "held_out_change": {a: {k: float(np.mean([d[k] for d in ds if k in d])) for k in ds[0]}
                                  for a, ds in drifts.items() if ds},
              "guard_share": {a: float(np.mean(v)) for a, v in shares.items() if v},
              "generalisation_change": {a: {n: {k: float(np.mean([d[n][k] for d in ds if k in d.get(n, {})]))
                                                for k in ds[0][n]} for n in ds[0]}
                                        for a, ds in set_drifts.items() if ds and ds[0]},
              "generalisation_takes": set_takes,
              "seconds": round(time.perf_counter() - t0, 1)}
    out = Path(args.out)
    write_json(out / "grades_cv.json", result)
    md = (f"Grades cross-validated by demonstration ({args.folds} folds x seeds {args.seeds}; settings "
          f"{result['settings']})\n\n"
          + markdown(result["before"], "before feedback") + "\n" + markdown(result["after"], "after feedback"))
    if result["held_out_change"]:
        md += ("\nChange of the held-out takes' figures after the update (mean over folds; the takes are never "
               "replayed):\n\n| | " + " | ".join(gf.HELD_OUT_KEYS) + " |\n" + "|---" * (len(gf.HELD_OUT_KEYS) + 1) + "|\n")
        for a, ch in result["held_out_change"].items():
            md += f"| {a} | " + " | ".join(f"{ch[k]:+.3f}" if k in ch else "—" for k in gf.HELD_OUT_KEYS) + " |\n"
        if result["generalisation_change"]:
            md += ("\nChange of the generalisation table's figures after the update (mean over folds):\n\n"
                   "| | set | takes of the action (the rule grades 1) | final >= 0.8 | on those the rule grades 1 "
                   "| AUC vs other |\n|---|---|---|---|---|---|\n")
            for a, by_set in result["generalisation_change"].items():
                for n, ch in by_set.items():
                    own, done = set_takes[a][n]
                    md += (f"| {a} | {n} | {own} ({done}) | {ch.get('final_ge_0.8', float('nan')):+.3f} | "
                           f"{ch.get('final_ge_0.8_rule_1', float('nan')):+.3f} | "
                           f"{ch.get('auc_other', float('nan')):+.3f} |\n")
        md += ("\nShare of the update the forgetting guard let through (mean over folds): "
               + ", ".join(f"{a} {v:.2f}" for a, v in result["guard_share"].items()) + "\n")
    write_text(out / "grades_cv.md", md)
    print(md)
    return result


if __name__ == "__main__":
    main(sys.argv[1:])
