"""``python -m lfo.feedback task=around db=review.sqlite``: close the loop from human grades.

1. Grades from the review database (and, optionally, a CSV imported first): clips whose mean
   grade is above ``positive_above`` (7) become positives, below ``negative_below`` (3)
   negatives; a rater's "went wrong at step k" mark makes the trajectory from step k on a
   negative (interactive feedback).
2. The progress model (newest version under ``<artifacts>/progress``) is updated into a *new*
   version folder (``lfo.models.update``); the old one is kept.
3. The agent re-performs the rated clips' layouts with the new model, and the clips are
   rendered (``lfo.render``) into ``<artifacts>/clips-<new version>/`` with ids that carry the
   version.
4. An A/B experiment old vs new (same layout) is queued in the database; raters see it on the
   review app's home page the next time they load it.
"""

from __future__ import annotations

import json
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfo.utils.cli import run_command
from lfo.utils.errors import InputError


@dataclass
class FeedbackResult:
    old_version: str
    new_version: str
    model_dir: Path
    positives: int
    negatives: int
    marked: int
    clips_dir: Path
    experiment: str
    pairs: int


def rated_version(store, action: str, version: str | None) -> str:
    """The model version whose clips of ``action`` were graded most (or ``version`` if given)."""
    rows = store.db.execute(
        "SELECT c.model_version, COUNT(*) FROM answers a JOIN items i ON i.id = a.item_id JOIN experiments e "
        "ON e.id = i.experiment_id JOIN clips c ON c.id = i.clip_a WHERE e.kind = 'grade' AND c.action = ? "
        "AND c.trajectory IS NOT NULL GROUP BY c.model_version", (action,)).fetchall()
    counts = Counter({r[0]: r[1] for r in rows})
    if version is not None:
        if version not in counts:
            raise InputError(f"no graded clips of {action!r} from model version {version!r} "
                             f"(graded versions: {sorted(str(v) for v in counts) or 'none'})", store.path)
        return version
    if not counts:
        raise InputError(f"no graded clips of {action!r} with trajectories in the database", store.path)
    return counts.most_common(1)[0][0]


def old_clips(store, action: str, version: str) -> list[dict]:
    """The clips of ``action`` by ``version`` that carry a trajectory, in layout order."""
    rows = store.db.execute("SELECT id FROM clips WHERE action = ? AND model_version IS ? AND trajectory IS NOT NULL",
                            (action, version)).fetchall()
    clips = [store.clip(r[0]) for r in rows]
    return sorted(clips, key=lambda c: (c["layout"] if c["layout"] is not None else 1 << 30, c["id"]))


def run_feedback(store, action: str, artifacts: Path, *, agent_name: str = "greedy_continuous",
                 agent_params: dict | None = None, positive_above: float = 7.0, negative_below: float = 3.0,
                 interactive: bool = True, version: str | None = None, out: Path | None = None,
                 epochs: int = 8, lr: float = 1e-3, seed: int = 0, time_budget: float | None = 5.0,
                 sim: str = "2d", view: str | None = None, inset: bool = True, width: int = 640,
                 height: int = 480, per_rater: int | None = None, progress_bar: bool = True) -> FeedbackResult:
    """The whole loop (see the module docstring); returns what it made."""
    from lfo.core.demonstration import Demonstration
    from lfo.core.layouts import Layout
    from lfo.models.persistence import latest_model_dir
    from lfo.models.progress import ProgressModel
    from lfo.models.update import update
    from lfo.perform import perform_layouts
    from lfo.render import render_batch
    from lfo.sim2d import Table
    from lfo.utils import atomic

    old_version = rated_version(store, action, version)
    fb = store.feedback_sets(action, positive_above, negative_below, model_version=old_version,
                             interactive=interactive)
    if not fb.positives and not fb.negatives:
        raise InputError(f"no feedback for {action!r} (model {old_version}): no clip has a mean grade above "
                         f"{positive_above} or below {negative_below}, and no step is marked", store.path)
    progress_root = artifacts / "progress"
    if not progress_root.is_dir():
        raise InputError(f"no progress model at {progress_root}; run `python -m lfo.train task={action}` first")
    model_dir = latest_model_dir(progress_root)
    new_dir = update(model_dir, fb.positives, fb.negatives, progress_root, epochs=epochs, lr=lr, seed=seed,
                     progress_bar=progress_bar)
    model = ProgressModel.load(new_dir)
    new_version = str(model.version)

    olds = old_clips(store, action, old_version)
    demos = [Demonstration.from_json(c["trajectory"], where=f"clip {c['id']}") for c in olds]
    table = Table(tuple(demos[0].table), float(demos[0].block_size))
    layouts = [Layout(np.asarray(d.start, dtype=float), d.moving) for d in demos]
    performed = perform_layouts(action, agent_name, dict(agent_params or {}), layouts, table, model, seed,
                                time_budget, None, None, progress_bar=progress_bar)
    view = view or Counter(c["view"] or "topdown" for c in olds).most_common(1)[0][0]
    out = out or artifacts / f"clips-{new_version}"
    manifest = render_batch(action, out, performed, model, new_version, view, inset, sim, width, height,
                            progress_bar=progress_bar)
    # ids carry the version (render names clips by action, index and agent only) and layouts
    # are the rated clips' own, so the A/B pairs line up and ids never collide with the old ones.
    for entry, old in zip(manifest["clips"], olds):
        entry["id"] = f"{entry['id']}-{new_version}"
        entry["layout"] = old["layout"]
    atomic.write_json(out / "manifest.json", manifest, indent=None)
    new_ids = store.add_manifest(out)
    pairs = [(old["id"], new) for old, new in zip(olds, new_ids)]
    name = f"ab-{action}-{old_version}-vs-{new_version}".replace(" ", "_")
    exp = store.ensure_experiment(name, "ab", pairs, title=f"A/B: {action} {old_version} vs {new_version}",
                                  per_rater=per_rater)
    return FeedbackResult(str(old_version), new_version, new_dir, len(fb.positive_clips),
                          len(fb.negatives), len(fb.marked), out, exp.name, len(pairs))


def main(cfg) -> int:
    from lfo.core.actions import parse_action
    from lfo.review.store import Store

    action = parse_action(cfg.task.action)
    db = Path(str(cfg.db)).expanduser().resolve()
    if not db.is_file():
        raise InputError("no review database here (run `python -m lfo.review clips=DIR db=...` first)", db)
    artifacts = Path(str(cfg.artifacts or f"artifacts/{cfg.task.name}")).expanduser().resolve()
    if float(cfg.negative_below) > float(cfg.positive_above):
        raise InputError(f"negative_below={cfg.negative_below} is above positive_above={cfg.positive_above}")
    for key in ("width", "height"):
        if int(cfg[key]) < 16 or int(cfg[key]) % 2:
            raise InputError(f"{key}={cfg[key]}: expected an even number of pixels >= 16")
    store = Store(db, seed=int(cfg.seed))
    if cfg.grades:
        imported = store.import_grades_csv(Path(str(cfg.grades)).expanduser().resolve())
        print(f"imported {imported['added']} grades ({imported['already']} already there) from {cfg.grades}")
    from lfo.perform import agent_choice

    agent_name, params = agent_choice(cfg)
    res = run_feedback(
        store, action, artifacts, agent_name=agent_name, agent_params=params,
        positive_above=float(cfg.positive_above), negative_below=float(cfg.negative_below),
        interactive=bool(cfg.interactive), version=None if cfg.version is None else str(cfg.version),
        out=None if cfg.out is None else Path(str(cfg.out)).expanduser().resolve(), epochs=int(cfg.epochs),
        lr=float(cfg.lr), seed=int(cfg.seed), time_budget=float(cfg.time_budget) if cfg.time_budget else None,
        sim=str(cfg.sim), view=None if cfg.view is None else str(cfg.view), inset=bool(cfg.inset),
        width=int(cfg.width), height=int(cfg.height),
        per_rater=None if cfg.per_rater is None else int(cfg.per_rater))
    print(f"feedback {action}: {res.positives} positives, {res.negatives} negatives ({res.marked} from marked steps) "
          f"-> progress model {res.old_version} updated to {res.new_version} at {res.model_dir} (old kept)")
    print(f"re-performed {res.pairs} layouts -> {res.clips_dir / 'manifest.json'}; A/B experiment "
          f"{res.experiment!r} ({res.pairs} pairs) queued in {db}")
    print(json.dumps({"model": str(res.model_dir), "clips": str(res.clips_dir), "experiment": res.experiment}))
    return 0


if __name__ == "__main__":
    raise SystemExit(run_command("feedback", main))
