"""What ``lfo.tune`` leaves in its folder, each file written atomically.

- ``best.yaml``: the best trial's searched values, in the shape ``lfo.train model=best.yaml`` reads
  (:mod:`lfo.pipeline.model_file`), headed by the score it reached and the base it was tuned on;
- ``trials.json`` (``lfo.tune/1``): every trial's configuration, metric per rung (split seed),
  figures per set, and how it ended (completed, stopped early by ASHA, error);
- ``results.csv``: one row per trial, for a spreadsheet;
- ``trials.png``: each trial's score over the split seeds done, the baseline and the best marked.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

from lfo.utils import atomic
from lfo.utils.jsonable import jsonable

FORMAT = "lfo.tune/1"
OBJECTIVE = ("mean over the split seeds of the mean of the held-out takes' (in-performer) and the scripted "
             "performers' (synthetic-style) share of own takes ending at final progress >= 0.8 and ROC AUC of own "
             "takes' final progress against the other actions' takes")


def nested(config: dict) -> dict:
    """``{"network.hidden": 32}`` -> ``{"network": {"hidden": 32}}``."""
    out: dict = {}
    for key, value in config.items():
        section, name = key.split(".")
        out.setdefault(section, {})[name] = value
    return out


def base_changes(base: dict) -> list[str]:
    """The base config's settings that differ from the defaults, as ``model.x.y=v`` overrides."""
    import dataclasses

    from lfo.models.config import ModelConfig
    from lfo.pipeline.model_file import hydra_value

    model = ModelConfig()
    defaults = dataclasses.asdict(model)
    out = []
    for key, value in base.items():
        if dataclasses.is_dataclass(getattr(model, key, None)):  # a section: its keys one by one
            out += [f"model.{key}.{k}={hydra_value(v)}" for k, v in value.items() if defaults[key].get(k) != v]
        elif defaults.get(key) != value:
            out.append(f"model.{key}={hydra_value(value)}")
    return out


def best_yaml(summary: dict, base: dict) -> str:
    """``best.yaml``: a model option file (also a ``tasks/model/`` option as it stands)."""
    import yaml

    best = summary["best"]
    baseline = next((t for t in summary["trials"] if t["baseline"]), None)
    scored = baseline is not None and baseline["score"] is not None
    versus = f" (the base config, trial {baseline['number']}: {baseline['score']:.3f})" if scored else ""
    changed = base_changes(base)
    head = [(f"# lfo.tune: the best of {len(summary['trials'])} trials for {summary['action']} "
             f"({summary['features']} features, split seeds {', '.join(map(str, summary['seeds']))}): trial "
             f"{best['number']}, score {best['score']:.3f}{versus}"),
            "# score: " + OBJECTIVE,
            f"# use: python -m lfo.train task={summary['task']} model=<this file> (or copy it into tasks/model/)",
            "# tuned on the base " + (" ".join(changed) if changed else "defaults (tasks/model/lstm.yaml)")]
    body = yaml.safe_dump({"defaults": ["lstm_schema", "_self_"], **nested(best["config"])}, sort_keys=False)
    return "\n".join(head) + "\n" + body


def results_csv(summary: dict) -> str:
    """One row per trial: its values, its score per split seed, the final score and how it ended."""
    keys = list(summary["space"])
    seeds = summary["seeds"]
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["trial", "id", "baseline", *keys, "status", "iterations", "score",
                *[f"seed_score_{s}" for s in seeds], "seconds", "error"])
    for t in summary["trials"]:
        per_seed = {r["split_seed"]: r["seed_score"] for r in t["rungs"]}
        w.writerow([t["number"], t["id"], t["baseline"], *[t["config"].get(k) for k in keys], t["status"],
                    t["iterations"], _num(t["score"]), *[_num(per_seed.get(s)) for s in seeds], t["seconds"],
                    t["error"] or ""])
    return buf.getvalue()


def _num(v) -> str:
    return "" if v is None else f"{v:.4f}"


def write_plot(path: Path, summary: dict) -> None:
    """``trials.png``: score over split seeds done, one line per trial (x where ASHA stopped it)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    best = (summary["best"] or {}).get("number")
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for t in summary["trials"]:
        xs = [r["iteration"] for r in t["rungs"]]
        ys = [r["score"] for r in t["rungs"]]
        if not xs:
            continue
        style = {"color": "0.6", "lw": 1, "alpha": 0.8}
        label = None
        if t["baseline"]:
            style, label = {"color": "k", "lw": 1.5, "ls": "--"}, f"trial {t['number']} (base config)"
        if t["number"] == best:
            style, label = {"color": "tab:red", "lw": 2.5}, f"trial {t['number']} (best)"
        ax.plot(xs, ys, marker="o", ms=3, label=label, **style)
        if t["stopped_early"]:
            ax.plot(xs[-1:], ys[-1:], "x", color="tab:blue", ms=8)
    ax.plot([], [], "x", color="tab:blue", label="stopped early")
    ax.set_xticks(range(1, len(summary["seeds"]) + 1))
    ax.set_xlabel("split seeds done (Tune iteration)")
    ax.set_ylabel("score (mean so far)")
    ax.set_title(f"lfo.tune {summary['action']}: {len(summary['trials'])} trials, {summary['seconds']:.0f} s")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    with atomic.atomic_path(path, suffix=".png") as tmp:
        fig.savefig(tmp, dpi=100, bbox_inches="tight")
    plt.close(fig)


def write_outputs(out: Path, summary: dict, base: dict) -> None:
    """Every output file (``best.yaml`` only when a trial finished: an earlier search's is removed)."""
    doc = jsonable({"format": FORMAT, "objective": OBJECTIVE, "base": base_changes(base), **summary})
    atomic.write_json(out / "trials.json", doc)
    atomic.write_text(out / "results.csv", results_csv(summary))
    write_plot(out / "trials.png", summary)
    if summary["best"] is not None:
        atomic.write_text(out / "best.yaml", best_yaml(summary, base))
    else:
        (out / "best.yaml").unlink(missing_ok=True)
