"""The agents stage's report: ``report.md``, its figures and the top-down clips of its agents.

What a user reads after ``python -m lfo.train``: every agent's evaluator score, final progress
and time on the same layouts, beside the original system's figures
(``../shared/docs/reference.md``), the policy-gradient learning curves, and a few clips.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from lfo.core.clips import Clip, clip_id, write_manifest
from lfo.evaluate import generalisation as gen
from lfo.evaluate import plots
from lfo.evaluate.metrics import spearman, summary
from lfo.evaluate.rules import evaluate
from lfo.sim2d.render import write_clip

#: The original's automatic-evaluator scores (``../shared/docs/reference.md``): "around" only,
#: original progress function / best of its feedback variants.
REFERENCE_AROUND = {
    "greedy-continuous": (0.19, 0.50), "greedy-discrete": (0.15, 0.37),
    "lookahead-continuous": (0.16, 0.60), "lookahead-discrete": (0.20, 0.65),
    "actor-critic-discrete": (None, 0.70),
}
#: The original's mean human grades (0-10) of its 2-D demonstrations, per action.
REFERENCE_HUMAN = {"closer": 5.4, "away": 6.48, "next_to": 5.55, "past": 6.38, "around": 2.75}
REFERENCE_SECONDS = "greedy 6-12 s, look-ahead 20-120 s per demonstration (2018 laptop)"


def reference(action: str) -> dict:
    """The original system's figures a report sets beside ours for ``action``."""
    return {"around_automatic": {k: list(v) for k, v in REFERENCE_AROUND.items()},
            "human_grade": REFERENCE_HUMAN.get(action), "seconds": REFERENCE_SECONDS}


def measure(demos: list, progress_model, action: str) -> tuple[dict, list[np.ndarray], list[float]]:
    """One agent's figures on its demonstrations: the evaluator's grades and mean, final progress,
    time, moves and refused moves; also each demonstration's progress curve and grade."""
    per_frame = [np.asarray(progress_model.score_poses(d.poses()[None], d.moving)[0], float) for d in demos]
    grades = [evaluate(d, action) for d in demos]
    final = [float(p[-1]) for p in per_frame]
    seconds = [float(d.seconds or 0.0) for d in demos]
    rho = spearman(final, grades)
    figures = {
        "evaluator": float(np.mean(grades)), "evaluator_scores": grades,
        "progress": float(np.mean(final)), "progress_values": [round(v, 4) for v in final],
        "seconds_median": float(np.median(seconds)), "seconds": summary(seconds),
        "steps_mean": float(np.mean([len(d.steps) for d in demos])),
        "refused": int(sum(not s.ok for d in demos for s in d.steps)),
        "progress_vs_evaluator_spearman": None if not np.isfinite(rho) else float(rho),
    }
    return figures, per_frame, grades


def headline(results: dict, default: dict) -> dict:
    """The figures ``lfo.train`` prints last: the default agent's score and time, the best agent."""
    return {
        f"evaluator, {default['name']} (target >= 0.9)": round(default["evaluator"], 3),
        f"median s / demo, {default['name']}": round(default["seconds_median"], 4),
        "best agent": max(results.values(), key=lambda e: e["evaluator"])["name"],
    }


def write_figures(report: dict, curves: dict, demos_by_agent: dict, out: Path) -> list[str]:
    """The report's PNGs under ``out/plots``: RL curves, score and time per agent, progress along demos."""
    action, agents = report["action"], report["agents"]
    written = []
    if curves:
        plots.rl_curves(curves, out / "plots" / "rl_curves.png", f"{action}: policy-gradient average return")
        written.append("plots/rl_curves.png")
    label = {k: v["name"] for k, v in agents.items()}
    plots.bars({label[k]: v["evaluator"] for k, v in agents.items()}, out / "plots" / "scores.png",
               "automatic evaluator (0-1)", f"{action}: score per agent ({report['n_layouts']} layouts)", reference=0.9)
    plots.bars({label[k]: v["seconds_median"] for k, v in agents.items()}, out / "plots" / "times.png",
               "median seconds per demonstration", f"{action}: time per agent", log=True)
    name = report["default_agent"] if report["default_agent"] in demos_by_agent else next(iter(demos_by_agent))
    shown, _, per_frame, _ = demos_by_agent[name]
    plots.progress_along({f"layout {i}": p for i, p in enumerate(per_frame[:8])}, out / "plots" / "progress_along.png",
                         title=f"{action}: progress along {shown} demonstrations")
    written += ["plots/scores.png", "plots/times.png", "plots/progress_along.png"]
    return written


def write_clips(action: str, demos_by_agent: dict, default_agent: str, clips_default: int, clips_other: int,
                version: str, out: Path) -> str:
    """Top-down H.264 clips of the first demonstrations of each agent under ``out/clips`` and their
    manifest: *diagnostic* clips, with the progress bar, for looking at the model (raters get
    ``lfo.render``'s clips, which show the scene and the sentence only)."""
    folder = out / "clips"
    clips = []
    for key, (label, demos, per_frame, grades) in demos_by_agent.items():
        k = clips_default if key == default_agent else clips_other
        for i in range(min(k, len(demos))):
            d = demos[i]
            cid = clip_id(action, f"{i:03d}", label)
            frames = write_clip(folder / f"{cid}.mp4", d, per_frame[i])
            clips.append(Clip(id=cid, folder=str(folder), file=f"{cid}.mp4", action=action, sentence=d.sentence,
                              layout=i, agent=label, model_version=version, view="topdown", frames=frames,
                              progress=round(float(per_frame[i][-1]), 4), evaluator=float(grades[i]),
                              trajectory=d.to_json(), diagnostic=True))  # they draw the progress bar
    write_manifest(folder, clips)
    return "clips/manifest.json"


def report_markdown(report: dict) -> str:
    """The human-readable report of one action's agents stage."""
    a = report["action"]
    lines = [
        f"# Agents on \"{a}\"",
        "",
        f"{report['n_layouts']} random layouts (seed {report['layout_seed']}, none used in training); "
        f"progress function: {report['progress_model']} ({report['model_version']}); sliding speed "
        f"{report['speed']:.3f} m/s at 30 fps. Automatic evaluator = the rules in `lfo.evaluate.rules` "
        "(0 / 0.5 / 1 per demonstration).",
        "",
        "| agent | evaluator | final progress | median s / demo | moves | refused | original (around, orig. / best) |",
        "|---|---|---|---|---|---|---|",
    ]
    for key, e in report["agents"].items():
        ref = REFERENCE_AROUND.get(e["name"]) if a == "around" else None
        ref_s = "—" if ref is None else " / ".join("—" if v is None else f"{v:.2f}" for v in ref)
        lines.append(f"| {e['name']} | {e['evaluator']:.2f} | {e['progress']:.2f} | {e['seconds_median']:.3f} | "
                     f"{e['steps_mean']:.1f} | {e['refused']} | {ref_s} |")
    lines += [
        "",
        f"The original took {report['reference']['seconds']}. Its human grade of its own 2-D "
        f"\"{a}\" demonstrations: {report['reference']['human_grade']}/10.",
        "",
    ]
    rl = {k: e for k, e in report["agents"].items() if e.get("curve")}
    if rl:
        lines += ["## Search vs policy gradient", "",
                  "Each policy is cloned from the captured takes' moves first (warm start), then trained by "
                  "policy gradient on the learned reward; the return is the progress an episode gains "
                  "(sampled moves, training layouts).", "",
                  "| agent | warm start: takes / moves | training s | episodes | first-tenth return | "
                  "last-tenth return | rise |", "|---|---|---|---|---|---|---|"]
        for e in rl.values():
            r = [c["return"] for c in e["curve"]]
            k = max(1, len(r) // 10)
            ws = e.get("warm_start") or {}
            ws_s = f"{ws['takes']} / {ws['moves']}" if ws.get("takes") else "none"
            lines.append(f"| {e['name']} | {ws_s} | {e['train_seconds']:.0f} | {e['curve'][-1]['episodes']} | "
                         f"{np.mean(r[:k]):.3f} | {np.mean(r[-k:]):.3f} | {np.mean(r[-k:]) - np.mean(r[:k]):+.3f} |")
        lines.append("")
    if report.get("generalisation"):
        lines += ["## The progress model beyond its performer", "",
                  "The models stage's protocol (`metrics.json`, `generalisation.md`): held-out takes of the "
                  "performer trained on, of another session, of other people (the 15-class recordings) and of "
                  "scripted performers far from it.", "", gen.table(report["generalisation"])]
    lines += grades_section(report.get("grades") or {})
    lines += [f"![{p}]({p})" for p in report.get("plots", [])]
    lines += ["", f"Clips: `{report['clips']}` (lfo.clips/1).", ""]
    return "\n".join(lines)


def model_metrics(out: Path, key: str) -> dict | None:
    """``key`` of the models stage's ``metrics.json`` in ``out`` (the stage that trained this folder's
    progress model: ``generalisation``, ``grades``), or None."""
    path = Path(out) / "metrics.json"
    try:
        rows = json.loads(path.read_text()).get(key) if path.is_file() else None
    except (OSError, ValueError):
        return None
    return rows if isinstance(rows, dict) else None


def grades_section(grades: dict) -> list[str]:
    """The report's lines on how the progress model ranks people's grades, with the raters' ceiling."""
    from lfo.evaluate.grades import markdown

    figures = {a: f for a, f in grades.items() if isinstance(f, dict)}
    if not figures:
        return []
    return ["## The progress model against people's grades", "",
            f"Final progress of the rated demonstrations in `{grades.get('ratings')}` against their mean grade: "
            "Spearman with its bootstrap 95 % interval, Kendall's τ, the success-failure gap (mean final progress "
            "of those graded ≥ 7 minus ≤ 3) and the raters' agreement with each other, the ceiling.", "",
            markdown(figures)]


def summary_table(reports: list[dict]) -> str:
    """One markdown table of evaluator scores, agents x actions, from several stage reports."""
    actions = [r["action"] for r in reports]
    agents: list[str] = []
    for r in reports:
        agents += [e["name"] for e in r["agents"].values() if e["name"] not in agents]
    lines = ["| agent | " + " | ".join(actions) + " |", "|---|" + "---|" * len(actions)]
    for name in agents:
        cells = []
        for r in reports:
            e = next((e for e in r["agents"].values() if e["name"] == name), None)
            cells.append("—" if e is None else f"{e['evaluator']:.2f} ({e['seconds_median']:.2f} s)")
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def load_report(path) -> dict:
    """A ``report.json`` read back."""
    return json.loads(Path(path).read_text(encoding="utf-8"))
