"""Ray throughput on this machine: sweep jobs and rendered clips with 1 and 2 workers, Ray's overhead.

``python scripts/bench.py cluster [--reps 3] [--jobs 4] [--clips 8] [--overhead-only]``. Each figure is the median
wall time of whole commands, as a user runs them:

- **sweep**: ``lfo.train -m task=<jobs actions> stage=models`` (a small budget) serially (Hydra's
  basic launcher) and with ``hydra/launcher=ray`` on a local Ray, 1 job at a time
  (``ray.num_cpus`` = every CPU) and 2 at a time (``ray.num_cpus=1``);
- **render**: ``lfo.render n=<clips>`` locally and with ``engine=ray workers=1|2``;
- **overhead**: a one-job sweep on Ray against the same job run serially, on a fresh local Ray
  (started for the run, as without ``ray.address``) and on a running one.

The Ray runs of the sweep and render rows use a cluster started once (``ray start --head`` on this
machine, as a lab would keep one running), so they show throughput, not Ray's start-up.

The projection to N machines assumes what the runs show: the jobs are independent and each
machine runs ``per_machine`` of them at once, so ``T(N) = overhead + ceil(J / (N per_machine)) t_job``.
"""

from __future__ import annotations

import argparse
import math
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ACTIONS = ["closer", "away", "past", "around", "next_to"]
#: one sweep job: a small progress model and classifier (about 20 s of training here)
BUDGET = ["stage=models", "model.training.max_epochs=8", "model.training.batches_per_epoch=8",
          "model.augmentation.rigid=1", "generalisation.styles=[]", "generalisation.cross_session=false"]
#: the one-job run whose Ray overhead is measured: as small as a job gets
ONE = ["stage=models", "model.training.max_epochs=3", "model.training.batches_per_epoch=4",
       "model.augmentation.rigid=1", "generalisation.styles=[]", "generalisation.cross_session=false"]


def timed(args: list[str], cwd: Path) -> float:
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", *args], cwd=cwd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"error: {' '.join(args[:3])} failed: {r.stderr.strip().splitlines()[-1:]}")
    return time.perf_counter() - t0


def median_of(reps: int, args: list[str], cwd: Path, clean: Path | None = None) -> float:
    times = []
    for _ in range(reps):
        if clean is not None:
            shutil.rmtree(clean, ignore_errors=True)
        times.append(timed(args, cwd))
    return round(statistics.median(times), 2)


def main(argv: list[str]) -> dict:
    p = argparse.ArgumentParser(prog="bench.py cluster")
    p.add_argument("--reps", type=int, default=3)
    p.add_argument("--sweep-reps", type=int, default=2, help="repetitions of the (longer) sweeps")
    p.add_argument("--jobs", type=int, default=4, help="sweep jobs (one action each, up to 5)")
    p.add_argument("--clips", type=int, default=16)
    p.add_argument("--overhead-only", action="store_true", help="only the one-job runs (Ray's overhead)")
    a = p.parse_args(argv)
    cpus = os.cpu_count() or 1
    root = Path(tempfile.mkdtemp(prefix="lfo-bench-cluster-"))
    timed(["lfo.synth", "out=data", "n=4", "seed=1"], root)
    jobs = ",".join(ACTIONS[: a.jobs])
    sweep = ["lfo.train", "-m", f"task={jobs}", "data=data", *BUDGET]
    multirun = root / "artifacts" / "multirun"
    out: dict = {"machine": {"cpus": cpus}, "reps": a.reps, "sweep_reps": a.sweep_reps}

    ray = str(Path(sys.executable).with_name("ray"))
    port = 6400 + os.getpid() % 1000
    subprocess.run([ray, "start", "--head", f"--port={port}", f"--num-cpus={cpus}", "--include-dashboard=false",
                    "--disable-usage-stats"], check=True, capture_output=True)
    address = f"ray.address=127.0.0.1:{port}"
    one = ["lfo.train", "-m", "task=closer", "data=data", *ONE]
    try:
        one_serial = median_of(a.reps, one, root, multirun)
        one_running = median_of(a.reps, [*one, "hydra/launcher=ray", address], root, multirun)
        if not a.overhead_only:
            serial = median_of(a.sweep_reps, sweep, root, multirun)
            ray1 = median_of(a.sweep_reps, [*sweep, "hydra/launcher=ray", address, f"ray.num_cpus={cpus}"], root,
                             multirun)
            ray2 = median_of(a.sweep_reps, [*sweep, "hydra/launcher=ray", address, "ray.num_cpus=1"], root, multirun)
            render = ["lfo.render", "task=closer", f"n={a.clips}", "reward=rules", "agent=greedy_continuous",
                      "time_budget=null", "width=320", "height=240", "out=clips"]
            local = median_of(a.reps, render, root)
            r1 = median_of(a.reps, [*render, "engine=ray", "workers=1", address], root)
            r2 = median_of(a.reps, [*render, "engine=ray", "workers=2", address], root)
    finally:
        subprocess.run([ray, "stop"], capture_output=True)
    one_ray = median_of(a.reps, [*one, "hydra/launcher=ray"], root, multirun)  # a local Ray started for the run
    overhead = round(one_ray - one_serial, 2)
    running = round(one_running - one_serial, 2)
    out["overhead"] = {"one_job_serial_s": one_serial, "one_job_fresh_local_ray_s": one_ray,
                       "one_job_running_cluster_s": one_running, "ray_overhead_fresh_s": overhead,
                       "ray_overhead_running_s": running, "target_s": 10, "met": max(overhead, running) <= 10}
    if a.overhead_only:
        shutil.rmtree(root, ignore_errors=True)
        return out
    out["sweep"] = {"jobs": a.jobs, "serial_s": serial, "ray_1_worker_s": ray1, "ray_2_workers_s": ray2,
                    "jobs_per_min": {"serial": round(60 * a.jobs / serial, 2), "ray_1": round(60 * a.jobs / ray1, 2),
                                     "ray_2": round(60 * a.jobs / ray2, 2)},
                    "speedup_2_vs_serial": round(serial / ray2, 2), "speedup_2_vs_1": round(ray1 / ray2, 2)}
    out["render"] = {"clips": a.clips, "local_s": local, "ray_1_worker_s": r1, "ray_2_workers_s": r2,
                     "clips_per_s": {"local": round(a.clips / local, 3), "ray_1": round(a.clips / r1, 3),
                                     "ray_2": round(a.clips / r2, 3)},
                     "speedup_2_vs_local": round(local / r2, 2), "speedup_2_vs_1": round(r1 / r2, 2)}

    t_job = (ray2 - max(running, 0)) * 2 / a.jobs  # seconds of one job with 2 at a time on this machine
    proj = {}
    for n in (1, 2, 4, 8, 16):
        for total in (20, 100):
            proj[f"{total} jobs on {n} machines"] = round(max(running, 0) + math.ceil(total / (2 * n)) * t_job, 1)
    out["projection"] = {"per_machine": 2, "t_job_s": round(t_job, 2), "sweep_s": proj,
                         "note": "independent jobs: the wall time falls as 1/N until N*2 exceeds the job count"}
    shutil.rmtree(root, ignore_errors=True)
    return out


if __name__ == "__main__":
    import json

    print(json.dumps(main(sys.argv[1:]), indent=1))
