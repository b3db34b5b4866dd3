"""``lfo.tune`` as a library call: the progress model's hyper-parameters searched with Ray Tune.

Each trial is one configuration of :data:`SPACE` over the base model settings, scored by the
generalisation protocol (:mod:`lfo.evaluate.generalisation`) the way ``stage=models`` measures a
run: per split seed, the takes split by demonstration (25 % of each action held out), the
task's progress model trained on the rest (with its reach copies and clean positives /
negatives), and its final progress measured on the held-out takes (in-performer) and on the
scripted performers of :data:`lfo.synth.performer.STYLES` (synthetic-style). A split seed's
figure is the mean of the two sets' "final >= 0.8" share and AUC of own takes against the
others; the trial's score is the mean over the split seeds done so far, reported after each one
(the Tune iteration), so ASHA stops trials that trail at a rung and Optuna's TPE proposes the
next configurations from the scores. Cross-session and cross-recording are left out: the first
retrains per session, the second needs the real 15-class recordings.

Determinism: a trial's figures depend only on its configuration and split seeds (its training
is seeded by the split seed, one torch thread); the configurations proposed depend on ``seed``
and, with more than one trial at a time, on the order in which trials finish.
"""

from __future__ import annotations

import logging
import math
import os
import tempfile
import time
from pathlib import Path

from lfo.utils.errors import InputError

#: The searched settings: dotted key -> (Tune domain, arguments). ``randint`` bounds are inclusive.
SPACE: dict[str, tuple] = {
    "network.hidden": ("choice", [16, 32, 48, 64, 96, 128]),  # LSTM units (the agents' scoring cost grows with it)
    "network.layers": ("choice", [1, 2]),  # stacked LSTM layers
    "training.lr": ("loguniform", 3e-4, 1e-2),  # Adam learning rate
    "training.weight_decay": ("loguniform", 1e-7, 1e-3),  # Adam L2 penalty
    "augmentation.rigid": ("randint", 0, 5),  # rotated / mirrored / shifted copies of every sequence
    "augmentation.stopped": ("randint", 0, 3),  # "stopped half-way" copies per own-action take
}
#: The metric Tune maximises (see the module's docstring).
METRIC = "score"
#: ASHA's rungs: every split seed is a rung (grace 1), half the trials go on at each.
GRACE, REDUCTION = 1, 2


def domain(key: str):
    """The Tune search domain of ``key``."""
    from ray import tune

    kind, *args = SPACE[key]
    if kind == "choice":
        return tune.choice(list(args[0]))
    if kind == "loguniform":
        return tune.loguniform(*args)
    return tune.randint(args[0], args[1] + 1)  # Tune's upper bound is exclusive


def describe(key: str) -> str:
    """``key``'s range as people write it (docs, trials.json)."""
    kind, *args = SPACE[key]
    if kind == "choice":
        return "one of " + ", ".join(str(v) for v in args[0])
    if kind == "loguniform":
        return f"log-uniform {args[0]:g}..{args[1]:g}"
    return f"integer {args[0]}..{args[1]}"


def in_space(key: str, value) -> bool:
    """Whether ``value`` can be proposed for ``key`` (the base config as the first trial)."""
    kind, *args = SPACE[key]
    if kind == "choice":
        return value in args[0]
    return args[0] <= value <= args[1]


def get_key(model: dict, key: str):
    """``model["network"]["hidden"]`` for ``key`` = ``network.hidden``."""
    section, name = key.split(".")
    return model[section][name]


def with_values(base: dict, config: dict):
    """The trial's :class:`~lfo.models.config.ModelConfig`: ``base`` (nested) with ``config``'s dotted keys set."""
    import copy

    from lfo.models.config import model_config

    raw = copy.deepcopy(base)
    for key, value in config.items():
        section, name = key.split(".")
        raw[section][name] = value.item() if hasattr(value, "item") else value  # numpy scalars from the sampler
    return model_config(raw)


def seed_figures(cfg, demos: list, styles: list, action: str, feature_set: str, split_seed: int) -> dict:
    """One split seed of the protocol: train the task's progress model as ``stage=models`` does, measure it."""
    from lfo.evaluate import generalisation as gen
    from lfo.evaluate.positives import clean_negatives, clean_positives, min_grades
    from lfo.models.datasets import split_by_demo
    from lfo.models.progress import train_progress
    from lfo.pipeline.stages.models import features_of, with_reach
    from lfo.utils.seeding import seed_everything

    seed_everything(split_seed)
    tr_idx, te_idx = split_by_demo(demos, float(cfg.test_fraction), split_seed)
    train = with_reach([demos[i] for i in tr_idx], cfg, split_seed)
    test = [demos[i] for i in te_idx]
    own, _ = clean_positives(train, action, min_grades(cfg.clean_positives))
    own, _ = clean_negatives(own, action, cfg.clean_negatives)
    t0 = time.perf_counter()
    model, hist = train_progress(own, action, features_of(cfg, action, feature_set), cfg.network, cfg.training,
                                 cfg.augmentation, split_seed, float(cfg.val_fraction), None, progress_bar=False)
    row = {"split_seed": split_seed, "train_seconds": round(time.perf_counter() - t0, 2), "epochs": hist["epochs"]}
    sets = {"in_performer": test, "synthetic_style": styles}
    parts = []
    for name, takes in sets.items():
        f = gen.figures({action: model}, None, takes)["actions"].get(action) if takes else None
        if f is None:
            continue
        row[name] = {"n_own": f["n_own"], "final_ge_0.8": f["final_ge_0.8"], "auc_other": f["auc_other"]}
        parts += [v for v in (f["final_ge_0.8"], f["auc_other"]) if v is not None]
    if not parts:
        raise InputError(f"split seed {split_seed}: no held-out takes of {action!r} to measure")
    row["seed_score"] = float(sum(parts) / len(parts))
    return row


def run_trial(config: dict, *, demos: list, styles: dict, base: dict, action: str, feature_set: str,
              seeds: list, threads: int) -> None:
    """The Tune function trainable: one report per split seed, the score the mean so far."""
    from ray import tune

    from lfo.pipeline.cluster.session import here
    from lfo.utils.seeding import set_threads

    set_threads(threads)
    cfg = with_values(base, config)
    node = here()["node_id"]
    done = []
    t0 = time.perf_counter()
    for split_seed in seeds:
        row = seed_figures(cfg, demos, styles.get(split_seed, []), action, feature_set, split_seed)
        done.append(row["seed_score"])
        flat = {"split_seed": split_seed, "seed_score": row["seed_score"], "epochs": row["epochs"], "node": node,
                "train_seconds": row["train_seconds"], "trial_seconds": round(time.perf_counter() - t0, 2)}
        for name in ("in_performer", "synthetic_style"):
            for k in ("final_ge_0.8", "auc_other"):
                value = (row.get(name) or {}).get(k)
                flat[f"{name}/{k}"] = math.nan if value is None else value
        tune.report({METRIC: float(sum(done) / len(done)), **flat})


def check(cfg) -> None:
    """What the schema cannot say about a tune config, refused before data or Ray are touched."""
    from lfo.features.encode import check_set
    from lfo.pipeline.cluster.session import task_options
    from lfo.synth.performer import STYLES

    if int(cfg.trials) < 1:
        raise InputError(f"trials={cfg.trials}: expected at least 1")
    seeds = [int(s) for s in cfg.seeds]
    if not seeds or len(set(seeds)) != len(seeds) or min(seeds) < 0:
        raise InputError(f"seeds={list(seeds)}: expected distinct split seeds >= 0, at least one")
    space = list(cfg.space)
    unknown = [k for k in space if k not in SPACE]
    if not space or unknown or len(set(space)) != len(space):
        raise InputError(f"space={space}: expected distinct keys among {', '.join(SPACE)}")
    styles = list(STYLES) if cfg.styles is None else list(cfg.styles)
    bad = [s for s in styles if s not in STYLES]
    if bad:
        raise InputError(f"styles: unknown style {bad[0]!r}; expected some of {', '.join(sorted(STYLES))}")
    if styles and int(cfg.takes) < 1:
        raise InputError(f"takes={cfg.takes}: expected at least 1 synthetic-style take per action and style")
    if int(cfg.max_concurrent) < 0 or int(cfg.threads) < 0:
        raise InputError(f"max_concurrent={cfg.max_concurrent} threads={cfg.threads}: expected >= 0")
    for key in ("trial_seconds", "time_budget"):
        if cfg.get(key) is not None and float(cfg[key]) <= 0:
            raise InputError(f"{key}={cfg[key]}: expected seconds > 0, or null")
    check_set(str(cfg.features))
    task_options(cfg.ray)  # ray.num_cpus > 0, ray.num_gpus >= 0


def base_point(base: dict, space: list[str]) -> dict | None:
    """The base config's values of the searched keys, or None where one lies outside the space."""
    point = {k: get_key(base, k) for k in space}
    return point if all(in_space(k, v) for k, v in point.items()) else None


class LineReporter:
    """One line per trial result (Tune's own table is switched off), and the trials' history."""

    def __init__(self, space: list[str], seeds: list[int], trials: int):
        self.space, self.seeds, self.trials = space, seeds, trials
        self.history: dict[str, dict] = {}

    def callback(self):
        """The :class:`ray.tune.Callback` that feeds this reporter (it holds no state of its own)."""
        from ray.tune import Callback

        reporter = self

        class _Lines(Callback):
            def on_trial_start(self, iteration, trials, trial, **info):
                reporter.start(trial, trials)

            def on_trial_result(self, iteration, trials, trial, result, **info):
                reporter.start(trial, trials)
                reporter.result(trial, result)

            def on_trial_complete(self, iteration, trials, trial, **info):
                reporter.start(trial, trials)
                reporter.end(trial, None)

            def on_trial_error(self, iteration, trials, trial, **info):
                reporter.start(trial, trials)
                reporter.end(trial, trial.error_file)

        return _Lines()

    def start(self, trial, trials: list) -> None:
        """Record ``trial``, numbered in the order the searcher proposed it (``trials``: Tune's list, in that order)."""
        if trial.trial_id not in self.history:
            number = next((i + 1 for i, t in enumerate(trials) if t is trial), len(self.history) + 1)
            self.history[trial.trial_id] = {"number": number, "id": trial.trial_id,
                                            "config": {k: _plain(trial.config[k]) for k in self.space},
                                            "results": [], "error": None, "ended": False}

    def result(self, trial, result: dict) -> None:
        h = self.history[trial.trial_id]
        h["results"].append({k: _plain(v) for k, v in result.items() if k in RESULT_KEYS or "/" in k})
        done = len(h["results"])
        values = " ".join(f"{k.split('.')[1]}={_short(v)}" for k, v in h["config"].items())
        print(f"trial {h['number']}/{self.trials} split seed {result['split_seed']} ({done}/{len(self.seeds)}): "
              f"{result['seed_score']:.3f}, mean {result[METRIC]:.3f} | {values} | {result['trial_seconds']:.0f} s",
              flush=True)

    def end(self, trial, error_file) -> None:
        h = self.history[trial.trial_id]
        h["ended"] = True
        if error_file:
            h["error"] = _error_line(error_file)
            print(f"trial {h['number']}/{self.trials} failed: {h['error']}", flush=True)
        elif len(h["results"]) < len(self.seeds):
            print(f"trial {h['number']}/{self.trials} stopped after {len(h['results'])} of {len(self.seeds)} "
                  f"split seeds (ASHA or the time budget)", flush=True)


#: The reported keys a trial's history keeps (besides the per-set figures, ``set/key``).
RESULT_KEYS = ("training_iteration", METRIC, "seed_score", "split_seed", "epochs", "train_seconds", "trial_seconds",
               "node")


def _plain(v):
    """A reported value as plain JSON-able Python (numpy scalars, NaN -> None)."""
    v = v.item() if hasattr(v, "item") else v
    return None if isinstance(v, float) and math.isnan(v) else v


def _short(v) -> str:
    return f"{v:.2g}" if isinstance(v, float) else str(v)


def _error_line(error_file) -> str:
    """The last line of a failed trial's error (the exception itself, not Ray's wrapping)."""
    try:
        lines = [ln.strip() for ln in Path(error_file).read_text(encoding="utf-8", errors="replace").splitlines()]
    except (OSError, TypeError):
        return "failed (no error file)"
    lines = [ln for ln in lines if ln]
    return lines[-1][:300] if lines else "failed"


def search(cfg, demos: list, styles: dict, base: dict, action: str) -> tuple[list[dict], float]:
    """Run the Tune search; return every trial's record (in start order) and the wall time."""
    import optuna
    from ray import tune
    from ray.tune.schedulers import ASHAScheduler
    from ray.tune.search.optuna import OptunaSearch

    from lfo.pipeline.cluster.session import connect

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    space, seeds, trials = list(cfg.space), [int(s) for s in cfg.seeds], int(cfg.trials)
    cluster = connect(cfg.ray.address)
    concurrent = min(trials, int(cfg.max_concurrent) or max(1, int(cluster["cpus"] // float(cfg.ray.num_cpus))))
    point = base_point(base, space) if cfg.baseline else None
    if cfg.baseline and point is None:
        print("note: the base config lies outside the search space; no baseline trial", flush=True)
    sampler = optuna.samplers.TPESampler(seed=int(cfg.seed), n_startup_trials=max(3, trials // 3))
    searcher = OptunaSearch(points_to_evaluate=[point] if point else None, sampler=sampler)
    scheduler = ASHAScheduler(time_attr="training_iteration", max_t=len(seeds), grace_period=GRACE,
                              reduction_factor=REDUCTION)
    trainable = tune.with_parameters(run_trial, demos=demos, styles=styles, base=base, action=action,
                                     feature_set=str(cfg.features), seeds=seeds, threads=int(cfg.threads))
    trainable = tune.with_resources(trainable, {"cpu": float(cfg.ray.num_cpus), "gpu": float(cfg.ray.num_gpus)})
    reporter = LineReporter(space, seeds, trials)
    stop = {"time_total_s": float(cfg.trial_seconds)} if cfg.trial_seconds else None
    nodes = f"{cluster['nodes']} node{'s' if cluster['nodes'] != 1 else ''}"
    print(f"tuning {action}: {trials} trial{'s' if trials != 1 else ''} over {', '.join(space)}; split seeds {seeds}; "
          f"{concurrent} at a time on {cluster['cpus']} CPUs ({nodes})", flush=True)
    _quiet_ray()
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="lfo-tune-") as storage:  # Tune's own files; ours go to out/
        tuner = tune.Tuner(
            trainable, param_space={k: domain(k) for k in space},
            tune_config=tune.TuneConfig(metric=METRIC, mode="max", search_alg=searcher, scheduler=scheduler,
                                        num_samples=trials, max_concurrent_trials=concurrent,
                                        time_budget_s=float(cfg.time_budget) if cfg.time_budget else None),
            run_config=tune.RunConfig(name="lfo-tune", storage_path=str(Path(storage).resolve()), verbose=0,
                                      callbacks=[reporter.callback()], stop=stop,
                                      failure_config=tune.FailureConfig(max_failures=0)))
        tuner.fit()  # a failed trial is recorded (LineReporter), not raised
    return sorted(reporter.history.values(), key=lambda h: h["number"]), time.perf_counter() - t0


def _quiet_ray() -> None:
    """Keep Tune's own output off the terminal: the new output engine prints its header and paths
    whatever ``verbose`` says, the legacy one is silent at 0; no result files of its own either
    (the trials' history is :class:`LineReporter`'s), and no tracebacks of failed trials (their
    last line is in trials.json and printed once)."""
    os.environ["RAY_AIR_NEW_OUTPUT"] = "0"
    os.environ["TUNE_DISABLE_AUTO_CALLBACK_LOGGERS"] = "1"
    for name in ("ray.tune", "ray.train", "ray.air"):  # a failed trial's traceback too: its last line is printed
        logging.getLogger(name).setLevel(logging.CRITICAL)


def records(history: list[dict], seeds: list[int], baseline: bool) -> list[dict]:
    """Each trial as written to trials.json: its configuration, its metric per rung, how it ended."""
    out = []
    for h in history:
        rungs = [{"iteration": int(r.get("training_iteration", i + 1)), "split_seed": r.get("split_seed"),
                  METRIC: r.get(METRIC), "seed_score": r.get("seed_score"), "epochs": r.get("epochs"),
                  "train_seconds": r.get("train_seconds"),
                  **{s: {k: r.get(f"{s}/{k}") for k in ("final_ge_0.8", "auc_other")}
                     for s in ("in_performer", "synthetic_style") if f"{s}/final_ge_0.8" in r}}
                 for i, r in enumerate(h["results"])]
        full = len(rungs) == len(seeds)
        status = "error" if h["error"] else ("completed" if full else "stopped early")
        out.append({"number": h["number"], "id": h["id"], "baseline": bool(baseline and h["number"] == 1),
                    "config": h["config"], "status": status, "stopped_early": status == "stopped early",
                    "iterations": len(rungs), METRIC: rungs[-1][METRIC] if rungs else None,
                    "seconds": h["results"][-1].get("trial_seconds") if h["results"] else None,
                    "node": h["results"][0].get("node") if h["results"] else None,
                    "rungs": rungs, "error": h["error"]})
    return out


def best_of(trials: list[dict]) -> dict | None:
    """The trial with the most split seeds done and, among those, the highest score (the earliest on a tie)."""
    scored = [t for t in trials if t[METRIC] is not None and t["status"] != "error"]
    if not scored:
        return None
    return max(scored, key=lambda t: (t["iterations"], t[METRIC], -t["number"]))


def style_takes(styles: list[str], takes: int, seeds: list[int]) -> dict:
    """The synthetic-style takes of each split seed (the protocol's: seeded like the run), generated once here."""
    from lfo.synth.default_data import style_demos

    return {s: style_demos(styles, takes, s) for s in seeds}


def tune_run(cfg) -> dict:
    """``python -m lfo.tune``: check, load the takes, search, write the outputs; return the summary."""
    from omegaconf import OmegaConf

    from lfo.core.actions import parse_action
    from lfo.pipeline.artifacts import artifacts_dir
    from lfo.pipeline.train import load_demonstrations
    from lfo.pipeline.tune_report import write_outputs
    from lfo.synth.performer import STYLES
    from lfo.utils.atomic import check_writable

    check(cfg)
    action = parse_action(cfg.task.action)
    out = Path(str(cfg.out)).expanduser() if cfg.out else artifacts_dir(None, str(cfg.task.name)) / "tune"
    out = check_writable(out, "out", folder=True)
    base = OmegaConf.to_container(cfg.model, resolve=True)
    data_path, captures = load_demonstrations(cfg.data, int(cfg.seed))
    if not any(d.action == action for d in captures.demos):
        raise InputError(f"no demonstrations of {action!r} to tune on", data_path)
    seeds = [int(s) for s in cfg.seeds]
    styles = sorted(STYLES) if cfg.styles is None else list(cfg.styles)
    by_seed = style_takes(styles, int(cfg.takes), seeds) if styles else {}
    history, seconds = search(cfg, captures.demos, by_seed, base, action)
    trials = records(history, seeds, bool(cfg.baseline) and base_point(base, list(cfg.space)) is not None)
    summary = {"task": str(cfg.task.name), "action": action, "out": str(out), "data": str(data_path),
               "demonstrations": len(captures.demos), "features": str(cfg.features), "seeds": seeds,
               "styles": styles, "takes": int(cfg.takes), "seed": int(cfg.seed), "seconds": round(seconds, 1),
               "space": {k: describe(k) for k in cfg.space}, "trials": trials, "best": best_of(trials)}
    write_outputs(out, summary, base)
    if summary["best"] is None:
        first = next((t["error"] for t in trials if t["error"]), "no trial reported a score")
        raise InputError(f"no trial finished (see {out / 'trials.json'}): {first}")
    return summary
