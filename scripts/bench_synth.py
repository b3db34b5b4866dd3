"""Synthetic sessions: ``python scripts/bench.py synth [--n 20] [--seed 0] [--repeats 3]``.

Times ``lfo.synth.sessions.generate_dataset`` (5 actions x N performances; median of the
repeats), reports the data set's size, then reads it back with ``lfo.capture.demos.load_captures``
and compares the demonstrations with the generator's truth (median / 95th percentile / max
position and yaw error over the frames in which a block was seen; issue 2: within 1 cm and 2°).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from lfo.synth.sessions import compare_to_truth, generate_dataset


def main(argv: list[str]) -> dict:
    ap = argparse.ArgumentParser(prog="bench.py synth")
    ap.add_argument("--n", type=int, default=20, help="performances per action")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    times, cpu = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for r in range(args.repeats):
            out = Path(tmp) / f"run{r}"
            t0, c0 = time.perf_counter(), time.process_time()
            paths = generate_dataset(out, n_per_action=args.n, seed=args.seed)
            times.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
        size = sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
        result = {"generate_s_median": statistics.median(times), "generate_cpu_s_median": statistics.median(cpu),
                  "sessions": len(paths),
                  "performances": 5 * args.n, "dataset_mb": size / 1e6}
        try:
            from lfo.capture.demos import load_captures
        except ImportError:
            result["roundtrip"] = "lfo.capture.demos not available"
            return result
        t0 = time.perf_counter()
        demos = load_captures(out).demos
        result["load_s"] = time.perf_counter() - t0
        result["roundtrip"] = compare_to_truth(demos, out).summary()
    return result
