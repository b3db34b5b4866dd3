"""Feature extraction throughput: ``python scripts/bench.py features [--n 1000] [--t 100] [--repeats 7]``.

Times ``lfo.features.extract`` on a batch of N random-walk sequences of T frames (two blocks,
yaw drift) for every feature set and reports the median frames per second (issue 3 target:
>= 100,000 frames/s). Also times the per-sequence loop, to show what batching buys.
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numpy as np

from lfo.features import FEATURE_SETS, extract, feature_names


def _poses(n: int, t: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    start = rng.uniform(-0.5, 0.5, (n, 1, 2, 3))
    steps = rng.normal(0, [0.008, 0.008, 0.02], (n, t, 2, 3))
    return start + np.cumsum(steps, axis=1), rng.integers(0, 2, n)


def _median_seconds(fn, repeats: int) -> float:
    fn()  # warm-up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(argv: list[str]) -> dict:
    ap = argparse.ArgumentParser(prog="bench.py features")
    ap.add_argument("--n", type=int, default=1000, help="sequences per batch")
    ap.add_argument("--t", type=int, default=100, help="frames per sequence")
    ap.add_argument("--repeats", type=int, default=7)
    args = ap.parse_args(argv)
    poses, moving = _poses(args.n, args.t)
    frames = args.n * args.t
    result = {"benchmark": "features", "n": args.n, "t": args.t, "frames": frames, "repeats": args.repeats,
              "cpus": os.cpu_count(), "target_frames_per_s": 100_000, "sets": {}}
    for fs in FEATURE_SETS:
        sec = _median_seconds(lambda: extract(poses, moving, feature_set=fs), args.repeats)
        result["sets"][fs] = {"dims": len(feature_names(fs)), "median_s": round(sec, 5),
                              "frames_per_s": round(frames / sec)}
    k = min(args.n, 100)
    sec = _median_seconds(lambda: [extract(p, int(m)) for p, m in zip(poses[:k], moving[:k])], args.repeats)
    result["loop_both_frames_per_s"] = round(k * args.t / sec)
    result["meets_target"] = all(v["frames_per_s"] >= 100_000 for v in result["sets"].values())
    return result
