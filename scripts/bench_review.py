"""Review app under load: ``python scripts/bench.py review [--raters 20] [--answers 50] [--no-durability]``.

1. Load: ``raters`` concurrent raters each submit ``answers`` grades to a real
   ``python -m lfo.review`` server -> exactly raters x answers rows, none lost or duplicated;
   median / p95 response time of ``POST /api/answers`` under that load.
2. Durability: the server is SIGKILLed in the middle of a load run and restarted; every answer
   that got a 2xx is still there, ``PRAGMA integrity_check`` is ok, resubmissions store nothing,
   and the run completes to exactly raters x answers rows.
"""

from __future__ import annotations

import argparse
import os
import tempfile


def main(argv: list[str]) -> dict:
    ap = argparse.ArgumentParser(prog="bench.py review")
    ap.add_argument("--raters", type=int, default=20)
    ap.add_argument("--answers", type=int, default=50)
    ap.add_argument("--no-durability", action="store_true")
    ap.add_argument("--kill-after", type=int, default=400, help="acknowledged answers before the SIGKILL")
    args = ap.parse_args(argv)

    from lfo.review.loadtest import durability_run, load_run

    with tempfile.TemporaryDirectory(prefix="lfo-bench-review-") as tmp:
        load = load_run(os.path.join(tmp, "load"), args.raters, args.answers)
        out = {"load": load, "cpus": os.cpu_count(),
               "ok": load["rows"] == args.raters * args.answers == load["acknowledged"]
               and load["lost"] == 0 and load["duplicated"] == 0 and load["integrity"] == "ok"}
        if not args.no_durability:
            dur = durability_run(os.path.join(tmp, "durable"), args.raters, args.answers, args.kill_after)
            out["durability"] = dur
            out["ok"] = out["ok"] and dur["lost_after_restart"] == 0 and dur["final_lost"] == 0 \
                and dur["final_duplicated"] == 0 and dur["final_rows"] == dur["expected_rows"] \
                and dur["integrity_after_restart"] == dur["final_integrity"] == "ok" and dur["resubmitted_new_rows"] == 0
    return out
