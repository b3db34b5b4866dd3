"""Benchmark: parse + project one real 3-4 MB ECAT session (``python scripts/bench.py capture``).

Times :func:`lfo.capture.demos.process_session` (read XML, fit the table, project and fuse
every face, clean, cut the demonstrations) on the largest session under ``--data``
(default ``../shared/data/ecat`` beside the repository); reports the median of ``--runs``.
Target: <= 0.5 s per session on the project's 2-core machine. The process CPU time is reported
beside the wall time: on a shared machine the wall time includes waiting for a core.
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv: list[str]) -> dict:
    from lfo.capture.demos import find_markers, process_session
    from lfo.capture.ecat import find_sessions, read_session
    from lfo.capture.projection import load_markers

    ap = argparse.ArgumentParser(prog="bench.py capture")
    ap.add_argument("--data", default=str(ROOT.parent / "shared" / "data" / "ecat"))
    ap.add_argument("--runs", type=int, default=7)
    args = ap.parse_args(argv)
    sessions = find_sessions(args.data)
    path = max(sessions, key=lambda p: p.stat().st_size)
    mpath = find_markers(path)
    protos = load_markers(mpath) if mpath else None
    process_session(path, prototypes=protos)  # warm-up (imports, page cache)
    parse, total, cpu = [], [], []
    for _ in range(args.runs):
        t0 = time.perf_counter()
        read_session(path)
        t1 = time.perf_counter()
        c1 = time.process_time()
        process_session(path, prototypes=protos)
        cpu.append(time.process_time() - c1)
        t2 = time.perf_counter()
        parse.append(t1 - t0)
        total.append(t2 - t1)
    med = statistics.median(total)
    return {
        "benchmark": "capture", "session": str(path), "megabytes": round(path.stat().st_size / 2**20, 2),
        "runs": args.runs, "parse_median_s": round(statistics.median(parse), 4),
        "session_median_s": round(med, 4), "session_cpu_median_s": round(statistics.median(cpu), 4),
        "target_s": 0.5, "meets_target": med <= 0.5,
    }
