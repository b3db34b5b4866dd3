"""``python -m lfo.feedback task=around db=review.sqlite``: close the loop from human grades.

With ``ratings=FILE`` (``lfo.ratings/1``) the grades come from that file instead, and are learnt
themselves (:mod:`lfo.pipeline.grades_feedback`); ``render=false`` stops after the new version.

1. Grades from the review database (and, optionally, a CSV imported first), learnt themselves
   (``objective=grades``, the default: as with ``ratings=``, the captures replayed against
   forgetting), or, with ``objective=thresholds``, clips whose mean grade is above
   ``positive_above`` (7) as positives and below ``negative_below`` (3) as negatives; a rater's
   "went wrong at step k" mark makes the trajectory from step k on a negative (interactive feedback).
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
from pathlib import Path

from lfo.pipeline.artifacts import artifacts_dir
from lfo.pipeline.commands import run_command
from lfo.utils.errors import InputError


def main(cfg) -> int:
    from lfo.core.actions import parse_action
    from lfo.pipeline.feedback import run_feedback
    from lfo.pipeline.perform import agent_choice
    from lfo.review.imports import import_grades_csv
    from lfo.review.store import Store

    action = parse_action(cfg.task.action)
    success_knot(cfg)  # both checked before anything is read
    guard_watch(cfg)
    if cfg.ratings is not None:
        return from_ratings(cfg, action)
    db = Path(str(cfg.db)).expanduser().resolve()
    if not db.is_file():
        raise InputError("no review database here (run `python -m lfo.review clips=DIR db=...` first)", db)
    artifacts = artifacts_dir(cfg.artifacts, cfg.task.name).resolve()
    if float(cfg.negative_below) > float(cfg.positive_above):
        raise InputError(f"negative_below={cfg.negative_below} is above positive_above={cfg.positive_above}")
    for key in ("width", "height"):
        if int(cfg[key]) < 16 or int(cfg[key]) % 2:
            raise InputError(f"{key}={cfg[key]}: expected an even number of pixels >= 16")
    store = Store(db, seed=int(cfg.seed))
    if cfg.grades:
        imported = import_grades_csv(store, Path(str(cfg.grades)).expanduser().resolve())
        print(f"imported {imported['added']} grades ({imported['already']} already there) from {cfg.grades}")
    agent_name, params = agent_choice(cfg)
    res = run_feedback(
        store, action, artifacts, agent_name=agent_name, agent_params=params,
        positive_above=float(cfg.positive_above), negative_below=float(cfg.negative_below),
        interactive=bool(cfg.interactive), version=None if cfg.version is None else str(cfg.version),
        out=None if cfg.out is None else Path(str(cfg.out)).expanduser().resolve(), epochs=int(cfg.epochs),
        lr=float(cfg.lr), seed=int(cfg.seed), time_budget=float(cfg.time_budget) if cfg.time_budget else None,
        sim=str(cfg.sim), view=None if cfg.view is None else str(cfg.view), inset=bool(cfg.inset),
        width=int(cfg.width), height=int(cfg.height),
        per_rater=None if cfg.per_rater is None else int(cfg.per_rater), objective=str(cfg.objective),
        data=None if cfg.data is None else str(cfg.data),
        grade_options={"epochs": int(cfg.grade_epochs), "rank_weight": float(cfg.rank_weight),
                       "point_weight": float(cfg.point_weight), "full_at": float(cfg.full_at),
                       "success": success_knot(cfg), "watch_every": guard_watch(cfg)})
    learnt = (f"{res.graded} graded clips learnt by their grades ({res.marked} marked steps as negatives)"
              if res.objective == "grades" else
              f"{res.positives} positives, {res.negatives} negatives ({res.marked} from marked steps)")
    print(f"feedback {action}: {learnt} -> progress model {res.old_version} updated to {res.new_version} at "
          f"{res.model_dir} (old kept)")
    print(f"re-performed {res.pairs} layouts -> {res.clips_dir / 'manifest.json'}; A/B experiment "
          f"{res.experiment!r} ({res.pairs} pairs) queued in {db}")
    print(json.dumps({"model": str(res.model_dir), "clips": str(res.clips_dir), "experiment": res.experiment}))
    return 0


def success_knot(cfg) -> tuple[float, float] | None:
    """``success=[GRADE, PROGRESS]``: the knot of the grade-to-level map, checked
    (:func:`lfo.models.update.checked_knot`), or None for the linear map."""
    from lfo.models.update import checked_knot

    if cfg.success is None:
        return None
    try:
        return checked_knot(cfg.success, float(cfg.full_at))
    except ValueError as e:
        raise InputError(f"success={cfg.success!r}: {e}") from None


def guard_watch(cfg) -> int:
    """``guard_watch=K``: every K-th training take of each action watched by the guard, not replayed
    (0 = off), checked (:func:`lfo.pipeline.grades_feedback.checked_watch`)."""
    from lfo.pipeline.grades_feedback import checked_watch

    try:
        return checked_watch(cfg.guard_watch)
    except ValueError as e:
        raise InputError(f"guard_watch={e}") from None


def from_ratings(cfg, action: str) -> int:
    """``ratings=FILE``: a new progress-model version from the file's grades (no database needed)."""
    from lfo.pipeline.grades_feedback import run_grades_feedback
    from lfo.pipeline.perform import agent_choice

    artifacts = artifacts_dir(cfg.artifacts, cfg.task.name).resolve()
    agent_name, params = agent_choice(cfg)
    res = run_grades_feedback(
        Path(str(cfg.ratings)).expanduser().resolve(), action, artifacts,
        data=None if cfg.data is None else str(cfg.data), epochs=int(cfg.grade_epochs), lr=float(cfg.lr),
        rank_weight=float(cfg.rank_weight), point_weight=float(cfg.point_weight), full_at=float(cfg.full_at),
        success=success_knot(cfg), guard_watch=guard_watch(cfg), seed=int(cfg.seed),
        render=bool(cfg.render), render_options={"agent": agent_name, "params": params, "view": cfg.view or "topdown",
                                                 "sim": str(cfg.sim), "inset": bool(cfg.inset), "width": int(cfg.width),
                                                 "height": int(cfg.height), "time_budget": cfg.time_budget})
    b, a = res.before[action], res.after[action]
    print(f"feedback {action}: {res.ratings} rated demonstrations -> progress model {res.old_version} updated to "
          f"{res.new_version} at {res.model_dir} (old kept) in {res.seconds:.0f} s; Spearman with the mean grade on "
          f"them {b['spearman']:.2f} -> {a['spearman']:.2f} (in-sample; scripts/grades_cv.py cross-validates)")
    if res.held_before and res.held_after:
        print("held-out takes (never replayed): " + ", ".join(
            f"{k} {res.held_before[k]:.2f} -> {res.held_after[k]:.2f}" for k in res.held_before))
    print(json.dumps({"model": str(res.model_dir), "clips": None if res.clips_dir is None else str(res.clips_dir)}))
    return 0


if __name__ == "__main__":
    raise SystemExit(run_command("feedback", main))
