"""Concurrent raters against a running review server (the load benchmark and durability test).

Each simulated rater (invited, so it has an access code) signs in, reads its queue of the grade experiment and submits answers
through ``POST /api/answers`` as fast as the server acknowledges them. Every acknowledged
(2xx) answer is recorded, so a test can check afterwards that none was lost.
"""

from __future__ import annotations

import random
import threading
import time
from dataclasses import dataclass, field

import httpx

from lfo.review import client


@dataclass
class LoadResult:
    acked: list[tuple[str, int, int]] = field(default_factory=list)  # (rater name, item id, answer id)
    latencies: list[float] = field(default_factory=list)  # seconds per answer request
    errors: list[str] = field(default_factory=list)
    seconds: float = 0.0
    lock: threading.Lock = field(default_factory=threading.Lock, repr=False)


def rater_names(raters: int, prefix: str = "rater") -> list[str]:
    """The names :func:`run_load` signs in as (invite these)."""
    return [f"{prefix}-{i:02d}" for i in range(raters)]


def _rater(base: str, name: str, code: str, experiment: int, n: int, seed: int, out: LoadResult,
           stop: threading.Event) -> None:
    rng = random.Random(seed)
    try:
        with client.rater(base, name, code) as c:
            queue = c.get(f"/api/experiments/{experiment}/queue").json()
            for entry in queue[:n]:
                if stop.is_set():
                    return
                grade = rng.randint(0, 10)
                t0 = time.perf_counter()
                resp = c.post("/api/answers", json={"experiment": experiment, "item": entry["item"], "grade": grade,
                                                    "comment": f"load test: {name} gives {grade}"})
                dt = time.perf_counter() - t0
                with out.lock:
                    out.latencies.append(dt)
                    if 200 <= resp.status_code < 300:
                        out.acked.append((name, entry["item"], resp.json()["answer_id"]))
                    else:
                        out.errors.append(f"{name}: {resp.status_code} {resp.text[:200]}")
    except httpx.HTTPError as exc:  # the server went away (the durability test kills it)
        with out.lock:
            out.errors.append(f"{name}: {type(exc).__name__}")


def run_load(base: str, codes: dict[str, str], answers: int = 50, experiment: int = 1, seed: int = 0,
             stop: threading.Event | None = None, out: LoadResult | None = None) -> LoadResult:
    """One thread per invited rater of ``codes`` (name -> access code), each submitting ``answers``
    grades concurrently; blocks until all finish.

    Pass ``out`` to watch the acknowledgements arrive from another thread.
    """
    out, stop = out or LoadResult(), stop or threading.Event()
    threads = [threading.Thread(target=_rater, args=(base, name, code, experiment, answers, seed + i, out, stop),
                                daemon=True) for i, (name, code) in enumerate(sorted(codes.items()))]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    out.seconds = time.perf_counter() - t0
    return out


def load_clips(folder, answers: int) -> None:
    """A grade experiment with ``answers`` clips (one encoded video, copied): each rater's queue."""
    from lfo.review.sample import make_sample_clips

    make_sample_clips(folder, layouts=answers, actions=("around",), versions=("v1",), frames=8, size=32,
                      reuse_video=True)


def check_store(db, acked: list[tuple[str, int, int]]) -> dict:
    """What the database holds against what was acknowledged: lost, duplicated, integrity."""
    from lfo.review import sql
    from lfo.review.store import Store

    s = Store(db)
    rows = sql.answers_by_rater_name(s.db)
    stored = {(r["name"], r["item_id"], r["id"]) for r in rows}
    pairs = [(r["name"], r["item_id"]) for r in rows]
    out = {"rows": len(rows), "lost": len(set(acked) - stored), "duplicated": len(pairs) - len(set(pairs)),
           "integrity": s.integrity_check()}
    s.close()
    return out


def load_run(workdir, raters: int = 20, answers: int = 50) -> dict:
    """``raters`` x ``answers`` concurrent answers against a fresh ``python -m lfo.review``."""
    from pathlib import Path

    from lfo.review.launch import start_server

    workdir = Path(workdir)
    load_clips(workdir / "clips", answers)
    db = workdir / "load.sqlite"
    with start_server(db, workdir / "clips", raters=rater_names(raters)) as server:
        res = run_load(server.url, server.codes, answers)
    lat = sorted(res.latencies)
    return {"raters": raters, "answers_each": answers, "acknowledged": len(res.acked), "errors": len(res.errors),
            "first_errors": res.errors[:3], **check_store(db, res.acked), "seconds": round(res.seconds, 3),
            "answers_per_s": round(len(res.acked) / res.seconds, 1) if res.seconds else None,
            "median_ms": round(1000 * lat[len(lat) // 2], 2) if lat else None,
            "p95_ms": round(1000 * lat[int(0.95 * (len(lat) - 1))], 2) if lat else None,
            "max_ms": round(1000 * lat[-1], 2) if lat else None}


def durability_run(workdir, raters: int = 8, answers: int = 25, kill_after: int = 60) -> dict:
    """SIGKILL the server once ``kill_after`` answers were acknowledged, restart it, finish the run.

    Returns counts: acknowledged before the kill, lost after restart (must be 0), the integrity
    check, whether resubmitting the acknowledged answers after the restart stored nothing new,
    and the final row count once every rater finished (must be raters x answers).
    """
    from pathlib import Path

    from lfo.review.launch import start_server

    workdir = Path(workdir)
    load_clips(workdir / "clips", answers)
    db = workdir / "durable.sqlite"
    stop = threading.Event()
    first = start_server(db, workdir / "clips", raters=rater_names(raters))
    codes = first.codes
    res = LoadResult()
    runner = threading.Thread(target=run_load, args=(first.url, codes, answers), kwargs={"stop": stop, "out": res})
    runner.start()
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and runner.is_alive() and len(res.acked) < kill_after:
        time.sleep(0.002)  # kill in the middle of the stream of answers
    first.kill()
    stop.set()
    runner.join(timeout=120)
    killed_at = len(res.acked)
    after_kill = check_store(db, res.acked)
    with start_server(db, workdir / "clips") as second:
        again = _resubmit(second.url, codes, res.acked)
        rest = run_load(second.url, codes, answers)  # everyone carries on where they were
    final = check_store(db, res.acked + rest.acked)
    return {"acknowledged_before_kill": killed_at, "rows_after_restart": after_kill["rows"],
            "lost_after_restart": after_kill["lost"], "integrity_after_restart": after_kill["integrity"],
            "resubmitted_new_rows": again, "final_rows": final["rows"], "final_lost": final["lost"],
            "final_duplicated": final["duplicated"], "final_integrity": final["integrity"],
            "expected_rows": raters * answers}


def _resubmit(base: str, codes: dict[str, str], acked: list[tuple[str, int, int]]) -> int:
    """Send every acknowledged answer again; return how many were stored anew (must be 0)."""
    created = 0
    by_rater: dict[str, list[int]] = {}
    for name, item, _ in acked:
        by_rater.setdefault(name, []).append(item)
    for name, items in by_rater.items():
        with client.rater(base, name, codes[name]) as c:
            for item in items:
                r = c.post("/api/answers", json={"experiment": 1, "item": item, "grade": 9})
                created += r.status_code == 201
    return created
