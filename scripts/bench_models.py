"""Benchmark of the models: ``python scripts/bench.py models [--threads 2] [--reps 30] [--no-train]
[--data DIR] [--action around[,away,past]]``.

1. Progress inference on the agents' hot path: one prefix (``begin``) and a batch of 1,000
   candidate continuations of 20 frames (``extend``), median wall time over ``reps`` runs,
   end to end (features + LSTM; target <= 50 ms on 2 cores), its two parts (the distinct
   feature rows, the gate-table LSTM of ``lfo.models.table_lstm``; ``qual`` only), and the
   path it replaced (every frame's feature row through ``nn.LSTM``) with the ratio. Several
   actions (``--action around,away,past``) are timed interleaved, rep by rep, so that the shared
   machine's slow spells hit each alike; ``over_first_action`` is each one's ratio to the first.
2. Training one action's progress model to its plateau (early stopping), with the stage's
   default configuration, on the real captures (``--data``, default ../shared/data/ecat) or,
   if absent, the synthetic default set. Target: <= 120 s.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

import numpy as np
import torch

REPO = Path(__file__).resolve().parents[1]


def _demos(data: str | None):
    from lfo.capture.demos import load_captures

    path = Path(data) if data else REPO.parent / "shared" / "data" / "ecat"
    if not path.exists():
        from lfo.synth.default_data import default_dataset

        path = default_dataset(0)
    return load_captures(path, margin=15).demos, str(path)


def main(argv: list[str]) -> dict:
    ap = argparse.ArgumentParser(prog="bench.py models")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--reps", type=int, default=30)
    ap.add_argument("--action", default="around", help="an action, or several (around,away,past) timed interleaved")
    ap.add_argument("--data", default=None)
    ap.add_argument("--no-train", action="store_true")
    ap.add_argument("--features", default=None,
                    help="feature set; default: the action's in tasks/train.yaml (the deployed model's)")
    args = ap.parse_args(argv)
    torch.set_num_threads(args.threads)
    from omegaconf import OmegaConf

    from lfo.models.datasets import split_by_demo
    from lfo.models.progress import train_progress
    from lfo.pipeline.commands import compose_config
    from lfo.pipeline.stages.models import features_of

    run_cfg = compose_config("train", ["task=around"])
    cfg = OmegaConf.to_object(run_cfg.model)
    hyper, train_cfg, data_cfg = cfg.network, cfg.training, cfg.augmentation
    demos, source = _demos(args.data)
    out: dict = {"threads": args.threads, "data": source, "load_average": os.getloadavg()}
    train = [demos[i] for i in split_by_demo(demos, float(cfg.test_fraction), 0)[0]]
    actions = args.action.split(",")
    if args.features is not None and len(actions) > 1:
        raise SystemExit("error: --features names one action's set; give one --action with it")
    setups = []
    for action in actions:
        features = args.features or features_of(cfg, action, str(run_cfg.features))
        if args.no_train:
            model, hist = train_progress(train, action, features, hyper, {"max_epochs": 1, "batches_per_epoch": 1},
                                         data_cfg, 0, float(cfg.val_fraction), progress_bar=False)
        else:
            t0 = time.perf_counter()
            model, hist = train_progress(train, action, features, hyper, train_cfg, data_cfg, 0,
                                         float(cfg.val_fraction), progress_bar=False)
            out.setdefault("train_by_action", {})[action] = {
                "action": action, "seconds": round(time.perf_counter() - t0, 2), "epochs": hist["epochs"],
                "best_epoch": hist["best_epoch"], "stopped": hist["stopped"], "target_s": 120}
        setups.append(_setup(model, demos, features))
    times = [{"extend": [], "features": [], "lstm": [], "dense": []} for _ in setups]  # per action, in order
    for _ in range(args.reps):  # interleaved, so that a slow spell of the shared machine hits every figure alike
        for s, t in zip(setups, times):
            _time_once(s, t)

    def ms(values):
        return round(1000 * statistics.median(values), 2) if values else None

    by_action = {}
    for action, s, t in zip(actions, setups, times):
        model = s["model"]
        by_action[action] = {
            "median_ms": ms(t["extend"]), "min_ms": round(1000 * min(t["extend"]), 2), "target_ms": 50,
            "features_median_ms": ms(t["features"]), "lstm_median_ms": ms(t["lstm"]),
            "dense_nn_lstm_median_ms": ms(t["dense"]),
            "dense_over_extend": round(statistics.median(t["dense"]) / statistics.median(t["extend"]), 2),
            "hidden": model.hyper["hidden"], "ensemble": model.hyper["ensemble"], "feature_set": s["features"],
            "features": model.encoder.dim,
            "over_first_action": round(statistics.median(t["extend"]) / statistics.median(times[0]["extend"]), 2),
        }
    out["inference_1000x20"] = by_action[actions[0]]
    if "train_by_action" in out:
        out["train"] = out["train_by_action"][actions[0]]
    if len(actions) > 1:
        out["inference_by_action"] = by_action
    return out


def _setup(model, demos, features: str) -> dict:
    """The benchmark's batch for ``model``: a 30-frame prefix of one of its action's takes and 1,000
    random 20-frame continuations of the mover, with the state, inputs and table they need."""
    rng = np.random.default_rng(0)
    demo = next(d for d in demos if d.action == model.action)
    prefix = demo.frames[:30]
    last = prefix[-1]
    steps = rng.normal(0, 0.004, (1000, 20, 2, 3)) * np.array([1, 1, 0.05])
    steps[:, :, 1 - demo.moving] = 0  # the static block stays put
    segs = last + np.cumsum(steps, axis=1)
    state = model.begin(prefix, demo.moving)
    prev = np.broadcast_to(last, (1000, 2, 3)).copy()
    start = np.broadcast_to(prefix[0], (1000, 2, 3)).copy()  # the take's first frame, for the sets measured from it
    h = state.h.expand(-1, 1000, -1).contiguous()
    c = state.c.expand(-1, 1000, -1).contiguous()
    rest = tuple(s.expand(1000, *s.shape[1:]).contiguous() for s in state.recurrent[2:])  # the swept bearing(s)
    table = model.encoder.encode_distinct(segs, demo.moving, prev=prev, start=start)  # None: continuous columns
    return {"model": model, "features": features, "state": state, "segs": segs, "moving": demo.moving, "prev": prev,
            "start": start, "hc": (h, c, *rest), "table": table}


def _time_once(s: dict, t: dict) -> None:
    """One timing of each figure: extend end to end, its two parts (table sets only), the dense path."""
    model, segs, moving = s["model"], s["segs"], s["moving"]
    t0 = time.perf_counter()
    model.extend(s["state"], segs)
    t["extend"].append(time.perf_counter() - t0)
    if s["table"] is not None:
        t0 = time.perf_counter()
        model.encoder.encode_distinct(segs, moving, prev=s["prev"], start=s["start"])
        t["features"].append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        model._run_rows(*s["table"], s["hc"], last_only=True)
        t["lstm"].append(time.perf_counter() - t0)
    t0 = time.perf_counter()  # what extend did before the gate table: every frame's row, nn.LSTM
    model._run(model.encoder.encode(segs, moving, prev=s["prev"], start=s["start"]), s["hc"], last_only=True)
    t["dense"].append(time.perf_counter() - t0)
