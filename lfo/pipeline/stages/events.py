"""``python -m lfo.train pipeline=events``: the manner x path slot model, cross-validated by session.

Sessions (never windows) are split into folds, stratified by class file, so no near-copy of a
test window is ever trained on. Every feature set (qual / quant / both) is trained with the
joint CRF and with independent heads on each fold (and each split seed); the table
reports mean and spread over folds x seeds beside the published figures; the CRF-trained model is
decoded both per window (``crf``) and along the session's windows (``crf_seq``). The best configuration
is then retrained on every session and saved as ``out_dir/model/``.

Outputs in ``out_dir``: ``model/`` (state dict + JSON), ``metrics.json``, ``results.md``,
``confusion_<slot>.png`` (held-out predictions of the best configuration).
"""

from __future__ import annotations

import dataclasses
import multiprocessing
import os
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping

import numpy as np

from lfo.capture.ecat_learning import SLOTS, LearningSession, read_sessions
from lfo.evaluate.events_report import confusion_plots, majority_baseline, results_table, scores, summarise
from lfo.features.events import EVENT_FEATURE_SETS, check_set, feature_names, session_features
from lfo.models.events import DECODERS, EventHParams, EventModel, WindowSet, make_windows
from lfo.utils.atomic import write_json, write_text
from lfo.utils.config import section
from lfo.utils.errors import InputError


@dataclass
class EventsConfig:
    """The events pipeline (``python -m lfo.train pipeline=events``; ``tasks/events/cv.yaml``)."""

    folds: int = 5  # cross-validation folds, split by SESSION (stratified by class file)
    split_seeds: int = 1  # repeat the cross-validation with this many fold shuffles (seed, seed+1, ...)
    feature_sets: list = field(default_factory=lambda: list(EVENT_FEATURE_SETS))  # qual | quant | both
    #: crf = joint MAP over training label combinations per window; crf_seq = + Viterbi over a
    #: session's windows; independent = per-slot argmax
    decoders: list = field(default_factory=lambda: list(DECODERS))
    hparams: EventHParams = field(default_factory=EventHParams)
    progress: bool = True  # progress bars
    workers: int = 0  # processes for the cross-validation (0 = up to 2; results do not depend on it)


#: The windows the cross-validation jobs read; set before the worker processes fork, so they inherit it.
_JOB_WINDOWS: dict[str, WindowSet] = {}


def events_config(value: EventsConfig | Mapping | None) -> EventsConfig:
    """``value`` as an :class:`EventsConfig` (a mapping's ``hparams`` is a mapping of overrides too)."""
    if isinstance(value, EventsConfig):
        return value
    raw = {k: v for k, v in dict(value or {}).items() if k != "name"}  # name: the task yaml of earlier releases
    if "hparams" in raw:
        raw["hparams"] = section(EventHParams, raw["hparams"], "events.hparams")
    return section(EventsConfig, raw, "events")


def session_folds(sessions: list[LearningSession], k: int, seed: int) -> dict[str, int]:
    """Fold index per session key: each class file's sessions dealt round-robin after a seeded shuffle."""
    if k < 2:
        raise InputError(f"folds must be >= 2, got {k}")
    rng = np.random.default_rng(seed)
    by_file: dict[str, list[str]] = {}
    for s in sessions:
        by_file.setdefault(s.file.name, []).append(s.key)
    out: dict[str, int] = {}
    offset = 0
    for name in sorted(by_file):
        keys = by_file[name]
        for j, i in enumerate(rng.permutation(len(keys))):
            out[keys[i]] = (j + offset) % k
        offset += len(keys)  # so small files don't all start at fold 0
    return out


def _training_loss(decoder: str) -> str:
    return "independent" if decoder == "independent" else "crf"


def fold_split(windows: WindowSet, fold: dict[str, int], k: int) -> tuple[WindowSet, WindowSet]:
    """(training, test) windows: the test windows are those of the sessions in fold ``k``."""
    test = np.array([fold[s] == k for s in windows.session], dtype=bool)
    return windows.subset(np.nonzero(~test)[0]), windows.subset(np.nonzero(test)[0])


def _fold_job(job: tuple, windows: WindowSet | None = None) -> list[tuple[str, dict, np.ndarray, np.ndarray]]:
    """Train on every fold but ``k`` and score fold ``k``: one (key, scores, true, pred) per decoder.

    ``windows``: the feature set's windows (a Ray task gets them from the object store); else the
    forked worker's inherited ``_JOB_WINDOWS``.
    """
    fs, decoders, hp, fold, k, split_seed, train_seed = job
    tr, te = fold_split(_JOB_WINDOWS[fs] if windows is None else windows, fold, k)
    trained: dict[str, EventModel] = {}
    out = []
    for dec in decoders:
        loss = _training_loss(dec)  # crf and crf_seq share one joint-trained model
        if loss not in trained:
            trained[loss] = EventModel.fit(tr, fs, hp, loss, seed=train_seed)
        pred = trained[loss].predict(te, dec)
        out.append((f"{fs}/{dec}", {"split_seed": split_seed, "fold": k, **scores(pred, te.labels)}, te.labels, pred))
    return out


def _ray_fold_job(job: tuple, windows: WindowSet):
    """A fold job as a Ray task, on one thread like a forked worker."""
    from lfo.utils.seeding import set_threads

    set_threads(1)
    return _fold_job(job, windows)


def _run_jobs_on_ray(jobs: list[tuple], ray_config, tick) -> list:
    """The fold jobs as Ray tasks on the cluster at ``ray_config.address``, results in job order."""
    import ray

    from lfo.pipeline.cluster.session import connect, task_options
    from lfo.pipeline.cluster.tasks import run_tasks

    connect(ray_config.address)
    refs = {fs: ray.put(w) for fs, w in _JOB_WINDOWS.items()}
    return run_tasks(_ray_fold_job, [(job, refs[job[0]]) for job in jobs], task_options(ray_config),
                     desc="events CV on Ray", on_result=lambda i, _r: tick(len(jobs[i][1])), progress=False)


def _run_jobs(jobs: list[tuple], workers: int, tick, ray_config=None) -> list:
    """Run the fold jobs in ``workers`` forked processes (in this one if 1), or as Ray tasks when
    ``ray_config.address`` names a cluster; results in job order.

    Each job seeds its own training, so the results do not depend on ``workers`` or the cluster.
    """
    if ray_config is not None and ray_config.address:
        return _run_jobs_on_ray(jobs, ray_config, tick)
    if workers <= 1 or "fork" not in multiprocessing.get_all_start_methods():  # the workers inherit the windows
        results = []
        for job in jobs:
            results.append(_fold_job(job))
            tick(len(job[1]))
        return results
    with ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("fork")) as pool:
        futures = [pool.submit(_fold_job, job) for job in jobs]
        for fut, job in zip(futures, jobs):
            fut.add_done_callback(_ticker(tick, len(job[1])))
        return [f.result() for f in futures]


def _ticker(tick, n: int):
    return lambda _future: tick(n)


def run_events_stage(data_path, cfg: EventsConfig | Mapping | None, out_dir, seed: int = 0, ray_config=None) -> dict:
    """Cross-validate the slot model on ``data_path``, train the best configuration, write reports.

    Args:
        data_path: an ``ecat_learning`` XML file or folder of them.
        cfg: the pipeline's settings (:class:`EventsConfig`; a mapping overrides its defaults,
            ``hparams`` too).
        out_dir: where ``model/``, ``metrics.json``, ``results.md`` and the confusion PNGs go.
        seed: base seed of the fold splits and of training.
        ray_config: a :class:`lfo.pipeline.cluster.session.RayConfig`; with an ``address``, the folds run
            as Ray tasks on that cluster instead of forked processes.

    Returns:
        A summary dict (best configuration, its mean scores, paths, seconds).
    """
    t0 = time.perf_counter()
    cfg = events_config(cfg)
    for fs in cfg.feature_sets:
        check_set(fs)
    for dec in cfg.decoders:
        if dec not in DECODERS:
            raise InputError(f"unknown decoder {dec!r}; expected some of {', '.join(DECODERS)}")
    hp = cfg.hparams
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)

    sessions = [s for s in read_sessions(data_path) if s.events]
    if len(sessions) < int(cfg.folds):
        raise InputError(f"{len(sessions)} labelled sessions, fewer than folds={cfg.folds}", data_path)
    both = {s.key: session_features(s, "both") for s in sessions}
    n_qual = len(feature_names("qual"))
    cols = {"qual": slice(0, n_qual), "quant": slice(n_qual, None), "both": slice(None)}
    windows = {fs: make_windows(sessions, fs, hp.context, hp.steps, {k: v[:, cols[fs]] for k, v in both.items()},
                                hp.session_steps) for fs in cfg.feature_sets}

    configs = [(fs, dec) for fs in cfg.feature_sets for dec in cfg.decoders]
    runs: dict[str, list[dict]] = {f"{fs}/{dec}": [] for fs, dec in configs}
    held: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {k: [] for k in runs}
    base_runs: list[dict] = []
    jobs = []
    first = windows[cfg.feature_sets[0]]
    for ss in range(int(cfg.split_seeds)):
        fold = session_folds(sessions, int(cfg.folds), seed + ss)
        for k in range(int(cfg.folds)):
            jobs += [(fs, list(cfg.decoders), hp, fold, k, seed + ss, seed + 1000 * ss + k)
                     for fs in cfg.feature_sets]
            tr, te = fold_split(first, fold, k)
            base_runs.append({"split_seed": seed + ss, "fold": k, **scores(majority_baseline(tr, te), te.labels)})
    workers = int(cfg.workers) or min(2, os.cpu_count() or 1)
    bar = None
    if cfg.progress:
        from tqdm import tqdm

        bar = tqdm(total=len(jobs) * len(cfg.decoders), desc="events CV on Ray" if ray_config is not None and ray_config.address else f"events CV ({workers} workers)", leave=False)
    _JOB_WINDOWS.clear()
    _JOB_WINDOWS.update(windows)
    try:
        for result in _run_jobs(jobs, workers, bar.update if bar is not None else lambda n: None, ray_config):
            for key, run, true, pred in result:
                runs[key].append(run)
                held[key].append((true, pred))
    finally:
        _JOB_WINDOWS.clear()
    if bar is not None:
        bar.close()
    summaries = {key: summarise(r) for key, r in runs.items()}
    best = max(summaries, key=lambda key: summaries[key]["mean"]["whole"])
    cv_seconds = time.perf_counter() - t0

    fs, dec = best.split("/")
    t1 = time.perf_counter()
    final = EventModel.fit(windows[fs], fs, hp, _training_loss(dec), seed=seed, progress=bool(cfg.progress))
    final.decoder = dec
    train_seconds = time.perf_counter() - t1
    final.save(out_dir / "model")
    true = np.concatenate([t for t, _ in held[best]])
    pred = np.concatenate([p for _, p in held[best]])
    plots = confusion_plots(out_dir, true, pred)
    metrics = {
        "format": "lfo.events.metrics/1",
        "protocol": {"split": "by session, stratified by class file", "folds": int(cfg.folds),
                     "split_seeds": int(cfg.split_seeds), "seed": seed, "sessions": len(sessions),
                     "windows": int(len(windows[fs].labels)), "data": str(data_path)},
        "hparams": dataclasses.asdict(hp), "configs": summaries, "baseline_majority": summarise(base_runs), "best": best,
        "final_model": {"path": "model", "feature_set": fs, "decoder": dec, "train_seconds": train_seconds,
                        "loss_history": final.history, "allowed_combinations": len(final.combos)},
        "confusion_png": plots, "cv_seconds": cv_seconds,
    }
    write_json(out_dir / "metrics.json", metrics)
    write_text(out_dir / "results.md", results_table(metrics))
    return {"best": best, "whole": summaries[best]["mean"]["whole"],
            "slots": {s: summaries[best]["mean"][s] for s in SLOTS}, "out": str(out_dir),
            "seconds": time.perf_counter() - t0}
