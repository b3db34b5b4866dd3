"""The feedback loop as a library call: human grades -> training sets -> a new model version -> new clips.

1. Grades from the review store become demonstrations (:func:`feedback_sets`). By default
   (``objective="grades"``) each graded clip is learnt with its grades themselves (:func:`grade_update`);
   with ``objective="thresholds"``, clips whose mean grade is above ``positive_above`` (7) are
   positives and below ``negative_below`` (3) negatives. Either way a rater's "went wrong at step
   k" mark makes the trajectory from step k on a negative.
2. The progress model (newest version under ``<artifacts>/progress``) is updated into a *new*
   version folder (:mod:`lfo.models.update`); the old one is kept.
3. The agent re-performs the rated clips' layouts with the new model and the clips are rendered
   into ``<artifacts>/clips-<new version>/`` with ids that carry the version.
4. An A/B experiment old vs new (same layout) is queued in the store.
"""

from __future__ import annotations

import dataclasses
import json
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfo.core.clips import write_manifest
from lfo.core.demonstration import Demonstration
from lfo.utils.errors import InputError


@dataclass
class FeedbackSets:
    """Demonstrations to update a progress model with, from human answers."""

    positives: list = dataclasses.field(default_factory=list)
    negatives: list = dataclasses.field(default_factory=list)
    positive_clips: list[str] = dataclasses.field(default_factory=list)
    negative_clips: list[str] = dataclasses.field(default_factory=list)
    marked: list[tuple[str, int]] = dataclasses.field(default_factory=list)  # (clip, wrong step)
    mean_grades: dict[str, float] = dataclasses.field(default_factory=dict)
    #: every graded clip's demonstration and its grades (what the grade objective learns from)
    graded: list = dataclasses.field(default_factory=list)
    #: the "went wrong at step k" parts alone (negatives under either objective)
    marked_parts: list = dataclasses.field(default_factory=list)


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
    objective: str = "thresholds"
    graded: int = 0


def rated_version(store, action: str, version: str | None) -> str:
    """The model version whose clips of ``action`` were graded most (or ``version`` if given)."""
    counts = Counter(store.graded_versions(action))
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
    clips = store.clips_with_trajectory(action, version)
    return sorted(clips, key=lambda c: (c["layout"] if c["layout"] is not None else 1 << 30, c["id"]))


def run_feedback(store, action: str, artifacts: Path, *, agent_name: str = "greedy_continuous",
                 agent_params: dict | None = None, positive_above: float = 7.0, negative_below: float = 3.0,
                 interactive: bool = True, version: str | None = None, out: Path | None = None,
                 epochs: int = 8, lr: float = 1e-3, seed: int = 0, time_budget: float | None = 5.0,
                 sim: str = "2d", view: str | None = None, inset: bool = True, width: int = 640,
                 height: int = 480, per_rater: int | None = None, progress_bar: bool = True,
                 objective: str = "grades", data: str | None = None, grade_options: dict | None = None) -> FeedbackResult:
    """The whole loop (see the module docstring); returns what it made.

    ``objective="grades"`` learns the grades themselves, as ``lfo.feedback ratings=FILE`` does
    (:func:`grade_update`: pairwise with the raters' disagreement as noise, final progress against
    the mean grade, the captures in ``data`` replayed against forgetting, the marked steps as
    negatives); ``"thresholds"`` keeps the clips above ``positive_above`` / below ``negative_below``.
    """
    from lfo.core.layouts import Layout
    from lfo.models.persistence import latest_model_dir
    from lfo.models.progress import ProgressModel
    from lfo.models.update import update
    from lfo.pipeline.perform import perform_layouts
    from lfo.pipeline.render import render_batch
    from lfo.sim2d import Table

    if objective not in ("grades", "thresholds"):
        raise InputError(f"objective={objective}: expected grades (learn the grades themselves) or thresholds")
    old_version = rated_version(store, action, version)
    fb = feedback_sets(store, action, positive_above, negative_below, model_version=old_version,
                       interactive=interactive)
    if objective == "grades" and len(fb.graded) < 2:
        raise InputError(f"no feedback for {action!r} (model {old_version}): the grade objective needs two graded "
                         f"clips with trajectories, found {len(fb.graded)}", store.path)
    if objective == "thresholds" and not fb.positives and not fb.negatives:
        raise InputError(f"no feedback for {action!r} (model {old_version}): no clip has a mean grade above "
                         f"{positive_above} or below {negative_below}, and no step is marked", store.path)
    progress_root = artifacts / "progress"
    if not progress_root.is_dir():
        raise InputError(f"no progress model at {progress_root}; run `python -m lfo.train task={action}` first")
    model_dir = latest_model_dir(progress_root)
    if objective == "grades":
        new_dir = grade_update(fb, model_dir, artifacts, data=data, lr=lr, seed=seed, progress_bar=progress_bar,
                               **(grade_options or {}))
    else:
        new_dir = update(model_dir, fb.positives, fb.negatives, progress_root, epochs=epochs, lr=lr, seed=seed,
                         progress_bar=progress_bar)
    model = ProgressModel.load(new_dir)
    new_version = str(model.version)

    olds = old_clips(store, action, old_version)
    demos = [Demonstration.from_json(c["trajectory"], where=f"clip {c['id']}") for c in olds]
    table = Table(tuple(demos[0].table), float(demos[0].block_size))
    layouts = [Layout(np.asarray(d.start, dtype=float), d.moving) for d in demos]
    performed = perform_layouts(action, agent_name, dict(agent_params or {}), layouts, table, model, seed,
                                time_budget, None, artifacts / "policies", progress_bar=progress_bar)
    view = view or Counter(c["view"] or "topdown" for c in olds).most_common(1)[0][0]
    out = out or artifacts / f"clips-{new_version}"
    rendered = render_batch(action, out, performed, model, new_version, view, inset, sim, width, height,
                            progress_bar=progress_bar)
    # ids carry the version (render names clips by action, index and agent only) and layouts
    # are the rated clips' own, so the A/B pairs line up and ids never collide with the old ones.
    write_manifest(out, [dataclasses.replace(c, id=f"{c.id}-{new_version}", layout=old["layout"])
                         for c, old in zip(rendered, olds)])
    new_ids = store.add_manifest(out)
    pairs = [(old["id"], new) for old, new in zip(olds, new_ids)]
    name = f"ab-{action}-{old_version}-vs-{new_version}".replace(" ", "_")
    exp = store.ensure_experiment(name, "ab", pairs, title=f"A/B: {action} {old_version} vs {new_version}",
                                  per_rater=per_rater)
    return FeedbackResult(str(old_version), new_version, new_dir, len(fb.positive_clips),
                          len(fb.negatives), len(fb.marked), out, exp.name, len(pairs), objective, len(fb.graded))


def grade_update(fb: FeedbackSets, model_dir: Path, artifacts: Path, *, data: str | None = None, lr: float = 1e-3,
                 seed: int = 0, progress_bar: bool = True, **options) -> Path:
    """The review store's grades learnt themselves into the next model version; its folder.

    The same update as ``ratings=FILE`` (:mod:`lfo.pipeline.grades_feedback`, its measured
    settings unless ``options`` say otherwise: ``epochs``, ``rank_weight``, ``point_weight``,
    ``full_at``, ``guard``), with the store's marked steps as negatives and the forgetting guard.
    """
    from lfo.models.progress import ProgressModel
    from lfo.models.update import save_next_version
    from lfo.pipeline import grades_feedback as gf
    from lfo.pipeline.train import load_demonstrations

    settings = {"epochs": gf.EPOCHS, "rank_weight": gf.RANK_WEIGHT, "point_weight": gf.POINT_WEIGHT,
                "full_at": gf.FULL_AT, "guard": gf.GUARD, **options}
    replay, _ = gf.split_replay(artifacts, load_demonstrations(gf.training_data(artifacts, data), seed)[1].demos)
    model = ProgressModel.load(model_dir)
    hist = gf.guarded_update(model, fb.graded, replay, negatives=fb.marked_parts, lr=lr, seed=seed,
                             progress_bar=progress_bar, **settings)
    return save_next_version(model, model_dir, artifacts / "progress", hist, objective="grades",
                             rated=len(fb.graded), marked=len(fb.marked_parts), replay=len(replay),
                             guard_share=(hist.get("guard") or {}).get("share"),
                             guard_watched=(hist.get("guard") or {}).get("watched"), **settings)


def feedback_sets(store, action: str, positive_above: float = 7.0, negative_below: float = 3.0,
                  model_version: str | None = None, interactive: bool = True) -> FeedbackSets:
    """Human grades -> demonstrations: mean grade > ``positive_above`` positive, < ``negative_below``
    negative; a marked "went wrong at step k" makes the trajectory from step k on a negative.

    Only clips of ``action`` (and ``model_version`` if given) with a trajectory count;
    ``interactive=False`` ignores the step marks.
    """
    rows = store.grades(action, model_version)
    grades: dict[str, list[int]] = {}
    marks: dict[str, set[int]] = {}
    trajs: dict[str, str | None] = {}
    for r in rows:
        grades.setdefault(r["id"], []).append(r["grade"])
        trajs[r["id"]] = r["trajectory"]
        if r["wrong_step"] is not None:
            marks.setdefault(r["id"], set()).add(r["wrong_step"])
    out = FeedbackSets()
    for cid, gs in grades.items():
        if trajs[cid] is None:
            continue
        demo = Demonstration.from_json(json.loads(trajs[cid]), where=f"clip {cid}")
        mean = float(np.mean(gs))
        out.mean_grades[cid] = mean
        from lfo.models.ranking import Graded  # torch: only once grades are there to learn

        out.graded.append(Graded(demo, tuple(float(g) for g in gs)))
        if mean > positive_above:
            out.positives.append(demo)
            out.positive_clips.append(cid)
        elif mean < negative_below:
            out.negatives.append(demo)
            out.negative_clips.append(cid)
        for k in sorted(marks.get(cid, ()) if interactive else ()):
            seg = demonstration_from_step(demo, k)
            if seg is not None:
                out.negatives.append(seg)
                out.marked_parts.append(seg)
                out.marked.append((cid, k))
    return out


def demonstration_from_step(demo, k: int):
    """The part of ``demo`` from step ``k`` on (start = the poses just before step k), or None."""
    if not 0 <= k < len(demo.steps):
        return None
    start = np.array(demo.start, dtype=float)
    for step in demo.steps[:k]:
        if step.ok:
            start[step.object] = step.to
    frames = None
    if demo.frames is not None and len(demo.frames):
        f0 = demo.step_frame_ends()[k - 1] if k > 0 else 0
        frames = demo.frames[f0:]
    source = dict(demo.source or {})
    source["wrong_step"] = k
    return dataclasses.replace(demo, start=start, steps=list(demo.steps[k:]), frames=frames, source=source)
