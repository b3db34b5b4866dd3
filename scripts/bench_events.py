"""Event slot model benchmark: ``python scripts/bench.py events [--data DIR] [--repeats 5]``.

Measures, on the shared ecat_learning recordings: reading + features, training to plateau (the
configured epochs, with the held-out whole-event accuracy of fold 0 every epoch, and the time at
which it first comes within 1 point of its best), and inference over all labelled windows
(median of repeats; features precomputed, and end to end from the XML once).
Targets (issue 7): training to plateau <= 10 min, inference over all windows <= 5 s.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import torch
import yaml

from lfo.capture.ecat_learning import read_sessions
from lfo.features.events import feature_names, session_features
from lfo.models.events import EventHParams, EventModel, make_windows
from lfo.pipeline.stages.events import fold_split, session_folds

REPO = Path(__file__).resolve().parents[1]


def main(argv: list[str]) -> dict:
    ap = argparse.ArgumentParser(prog="bench.py events")
    ap.add_argument("--data", default=str(REPO.parent / "shared" / "data" / "ecat_learning"))
    ap.add_argument("--features", default="both", choices=["qual", "quant", "both"])
    ap.add_argument("--decoder", default="crf_seq", choices=["crf", "crf_seq", "independent"])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args(argv)
    task = yaml.safe_load((REPO / "tasks" / "task" / "events.yaml").read_text())
    hp = EventHParams.from_dict({**task["hparams"], "threads": args.threads})
    torch.set_num_threads(args.threads)

    t = time.perf_counter()
    sessions = [s for s in read_sessions(args.data) if s.events]
    t_read = time.perf_counter() - t
    t = time.perf_counter()
    feats = {s.key: session_features(s, args.features) for s in sessions}
    t_feat = time.perf_counter() - t
    w = make_windows(sessions, args.features, hp.context, hp.steps, feats, hp.session_steps)

    fold = session_folds(sessions, int(task["folds"]), seed=0)
    tr, te = fold_split(w, fold, 0)
    curve: list[tuple[float, float]] = []
    t0 = time.perf_counter()
    eval_time = [0.0]

    def cb(epoch: int, model: EventModel) -> None:
        te0 = time.perf_counter()
        acc = float((model.predict(te) == te.labels).all(1).mean())
        eval_time[0] += time.perf_counter() - te0
        curve.append((time.perf_counter() - t0 - eval_time[0], acc))

    EventModel.fit(tr, args.features, hp, args.decoder, seed=0, callback=cb)
    best = max(a for _, a in curve)
    plateau = next((s, a, i + 1) for i, (s, a) in enumerate(curve) if a >= best - 0.01)

    t = time.perf_counter()
    model = EventModel.fit(w, args.features, hp, args.decoder, seed=0)
    t_full = time.perf_counter() - t
    times = []
    for _ in range(args.repeats):
        t = time.perf_counter()
        model.predict(w)
        times.append(time.perf_counter() - t)
    t = time.perf_counter()
    ss = [s for s in read_sessions(args.data) if s.events]
    w2 = make_windows(ss, args.features, hp.context, hp.steps, session_steps=hp.session_steps)
    model.predict(w2)
    t_e2e = time.perf_counter() - t
    return {
        "config": f"{args.features}/{args.decoder}", "threads": args.threads, "sessions": len(sessions),
        "windows": int(len(w.labels)), "features": len(feature_names(args.features)),
        "read_s": round(t_read, 3), "features_s": round(t_feat, 3),
        "train_fold0_curve": [(round(s, 1), round(a, 4)) for s, a in curve],
        "plateau": {"seconds": round(plateau[0], 1), "epoch": plateau[2], "whole_acc": round(plateau[1], 4),
                    "best_whole_acc": round(best, 4)},
        "train_all_sessions_s": round(t_full, 1), "epochs": hp.epochs,
        "inference_all_windows_median_s": round(statistics.median(times), 4),
        "inference_end_to_end_s": round(t_e2e, 3),
        "targets": {"train_to_plateau_s": 600, "inference_s": 5},
    }
