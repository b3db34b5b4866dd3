"""Feedback from an ``lfo.ratings/1`` file: people's grades -> a new progress-model version.

``python -m lfo.feedback task=<action> ratings=FILE [render=false]``. The grades themselves are
learnt (:mod:`lfo.models.ranking`: pairwise on final progress with the raters' disagreement as
noise, and each demonstration's mean grade as a level), together with the ordinary objective on
the model's own training captures, replayed so the model does not forget them. The old version
is never touched; the new one is ``<artifacts>/progress/v<N+1>/`` with ``feedback.json`` beside
it (the agreement with the grades before and after, on the ratings learnt from; the
cross-validated figure is ``scripts/grades_cv.py``'s). With ``render=true`` the rated layouts
are re-performed with the new model and rendered into ``<artifacts>/clips-<new version>/``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from lfo.utils.errors import InputError

#: The grade update's settings (measured by scripts/grades_cv.py; docs/models.md "Human grades").
EPOCHS, LR, RANK_WEIGHT, POINT_WEIGHT, FULL_AT = 16, 1e-3, 0.25, 2.0, 10.0


@dataclass
class GradesFeedback:
    old_version: str
    new_version: str
    model_dir: Path
    ratings: int
    before: dict
    after: dict
    seconds: float
    held_before: dict | None = None
    held_after: dict | None = None
    clips_dir: Path | None = None


def training_data(artifacts: Path, data: str | None) -> str | None:
    """What the model was trained on: ``data`` if given, else the ``data`` of the ``config.yaml``
    that ``lfo.train`` wrote beside the model (null: the embedded default set); a path that is not
    there is an InputError saying to give ``data=``."""
    from lfo.pipeline.train import DEFAULT_DATA

    where = "data="
    if data is None:
        config = artifacts / "config.yaml"
        if config.is_file():
            from omegaconf import OmegaConf

            data, where = OmegaConf.load(config).get("data"), f"{config}: data"
    if data is None or str(data) in DEFAULT_DATA:
        return None if data is None else str(data)
    path = Path(str(data)).expanduser()
    if not path.exists():
        raise InputError(f"{where}: the captures {data} to replay against forgetting are not here "
                         "(run from where lfo.train ran, or give data=PATH)")
    return str(path.resolve())


#: The held-out figures that must not drop (docs/models.md: "not more than 0.02").
HELD_OUT_KEYS = ("spearman_median", "final_ge_0.8_fraction", "final_ge_0.8_fraction_rule_1", "auc_other",
                 "auc_reversed", "voc_median", "gap_rule")


def split_replay(artifacts: Path, demos: list) -> tuple[list, list]:
    """(replay, held out): the captures the model trained on, and the held-out takes its
    ``metrics.json`` lists (``split.test_demos``), kept out of the replay so that the held-out
    figures after the update still measure something the update never saw."""
    from lfo.core.limits import read_json
    from lfo.evaluate.heldout import demo_id

    metrics = artifacts / "metrics.json"
    split = (read_json(metrics).get("split") or {}) if metrics.is_file() else {}
    held = set(split.get("test_demos") or [])
    return [d for d in demos if demo_id(d) not in held], [d for d in demos if demo_id(d) in held]


#: The forgetting guard: the most a guarded figure may drop in an update, and those figures of the
#: model's action on the replayed captures (docs/models.md "Human grades").
GUARD = 0.02
GUARDED = ("final_ge_0.8_fraction", "auc_other", "auc_reversed")
#: The guard's optional second set (``styles=``; scripts/grades_cv.py ``--guard-styles N``): the
#: scripted performers of :data:`lfo.synth.performer.STYLES`, under their own seed. The
#: generalisation table's styles are seeded like the run (0, 1, ...) and lfo.tune's by the split
#: seed, so this set is never the one reported. Off by default: measured, it cost the pooled
#: Spearman 0.654 -> 0.56-0.60 and still did not hold the table's 24-take figures (docs/models.md).
GUARD_STYLE_SEED = 7919
#: The guard's unanchored takes (``guard_watch``): with K > 0, every K-th training take of each
#: action is kept out of the replay and watched instead (their mean final progress and "final >= 0.8").
#: The replayed takes are anchored by the update itself and barely move; takes it does not anchor
#: move as new takes do. Off by default. Measured with K = 4 (docs/models.md): the table's losses
#: shrink (away's styles -0.125 -> -0.058, closer's recordings -0.10 -> -0.076) for pooled rho
#: 0.744 -> 0.729, but a small set of grades may be vetoed whole (the mean of a few watched takes
#: must hold within the guard's 0.02).
GUARD_WATCH = 0
#: The shares of the update tried, largest first, until the guard holds (0 = the model as it was).
MIXES = (1.0, 0.75, 0.5, 0.35, 0.2, 0.1, 0.0)


def guard_styles(takes: int, seed: int = GUARD_STYLE_SEED) -> list:
    """``takes`` scripted-style takes per action and style for the guard (generated once, then
    cached like the default set)."""
    from lfo.synth.default_data import style_demos
    from lfo.synth.performer import STYLES

    return style_demos(sorted(STYLES), takes, seed)


def checked_figures(figures) -> tuple[str, ...]:
    """``figures`` as a tuple of held-out figures (:data:`HELD_OUT_KEYS`). A misspelt name would
    measure nothing, and a guard holding nothing lets the whole update through."""
    figures = tuple(figures)
    unknown = [f for f in figures if f not in HELD_OUT_KEYS]
    if unknown or not figures:
        raise ValueError(f"guard figures {unknown or '(none)'}: expected some of {', '.join(HELD_OUT_KEYS)}")
    return figures


def guarded_update(model, graded: list, replay: list, *, guard: float | None = GUARD, styles: list | None = None,
                   figures: tuple[str, ...] = GUARDED, watch_every: int = GUARD_WATCH, **settings) -> dict:
    """:func:`lfo.models.update.fine_tune_with_grades`, then the forgetting guard; the history,
    with the guard's ``{"share", "before", "after"}``.

    The grades pull final progress of the rated demonstrations towards their mean grade, and
    takes that look alike follow them down. So the update is taken only as far as the takes it
    must not forget allow: the weights become ``(1 - a) old + a new`` for the largest share ``a``
    of :data:`MIXES` at which no guarded figure falls by more than ``guard`` (mixing fine-tuned
    weights with their start keeps what the start knew: WiSE-FT, Wortsman et al. 2022). Guarded
    are :data:`GUARDED` on the replayed captures (the training takes, never the held-out ones)
    and, given ``styles`` (:func:`guard_styles`), "final >= 0.8" and AUC vs the other actions on
    them; and, with ``watch_every`` > 0, the mean final progress and "final >= 0.8" of the takes
    :func:`watched_apart` keeps out of the replay. ``guard=None`` takes the whole update, and
    replays every take.
    """
    import copy

    from lfo.models.update import fine_tune_with_grades

    figures = checked_figures(figures)
    watch = []
    if guard is not None:
        replay, watch = watched_apart(replay, watch_every)
    old = copy.deepcopy(model.net.state_dict())
    base = guard_figures(model, replay, styles, figures, watch) if guard is not None else None
    hist = fine_tune_with_grades(model, graded, replay, **settings)
    if base is None:
        return hist
    new = copy.deepcopy(model.net.state_dict())
    for share in MIXES:
        model.net.load_state_dict({k: (1 - share) * old[k] + share * new[k] if old[k].is_floating_point() else new[k]
                                   for k in old})
        now = guard_figures(model, replay, styles, figures, watch)
        if all(now[k] >= base[k] - guard for k in base):
            break
    model.net.eval()
    hist["guard"] = {"share": share, "max_drop": guard, "styles": len(styles or []), "watched": len(watch),
                     "before": base, "after": now}
    return hist


def checked_watch(every) -> int:
    """``every`` as the guard's watch step: 0 (off) or K >= 2 (K = 1 would replay nothing)."""
    k = int(every)
    if k < 0 or k == 1:
        raise ValueError(f"{k}: expected 0 (off) or K >= 2 (every K-th take watched)")
    return k


def watched_apart(replay: list, every: int = GUARD_WATCH) -> tuple[list, list]:
    """(replayed, watched): every ``every``-th take of each action, in order, kept out of the replay
    for the guard to watch (``every`` <= 0: none)."""
    if every <= 0:
        return list(replay), []
    seen: dict = {}
    kept, watched = [], []
    for d in replay:
        seen[d.action] = seen.get(d.action, 0) + 1
        (watched if seen[d.action] % every == 0 else kept).append(d)
    return kept, watched


def guard_figures(model, replay: list, styles: list | None, figures: tuple[str, ...] = GUARDED,
                  watch: list | None = None) -> dict:
    """The guarded figures: :data:`GUARDED` on ``replay``; ``styles/final_ge_0.8`` and
    ``styles/auc_other`` (the generalisation table's) on ``styles`` where it holds the action's takes;
    ``watch/final_mean`` and ``watch/final_ge_0.8`` on the action's takes in ``watch``."""
    import numpy as np

    from lfo.evaluate import generalisation as gen

    out = _guarded(model, replay, figures)
    if styles:
        f = gen.figures({model.action: model}, None, styles)["actions"].get(model.action) or {}
        out.update({f"styles/{k}": float(f[k]) for k in ("final_ge_0.8", "auc_other") if f.get(k) is not None})
    own = [d for d in watch or [] if d.action == model.action]
    if own:
        finals = np.asarray(model.final_progress(own))
        out.update({"watch/final_mean": float(finals.mean()), "watch/final_ge_0.8": float(np.mean(finals >= 0.8))})
    return out


def _guarded(model, demos: list, figures: tuple[str, ...] = GUARDED) -> dict:
    from lfo.evaluate.heldout import progress_metrics

    model.net.eval()
    m = progress_metrics(model, demos)
    return {k: float(m[k]) for k in figures if m.get(k) is not None}


def held_out_figures(model, test: list) -> dict | None:
    """The headline held-out figures of ``model`` on ``test`` (None without held-out takes of its action)."""
    from lfo.evaluate.heldout import progress_metrics

    if not any(d.action == model.action for d in test):
        return None
    m = progress_metrics(model, test)
    return {k: m[k] for k in HELD_OUT_KEYS if m.get(k) is not None}


def graded(ratings, scale: tuple[float, float] = (0.0, 10.0)) -> list:
    """:class:`lfo.models.ranking.Graded` of each rating, its grades mapped from ``scale`` onto 0..10
    (the noise floor of the pairwise targets is in those units)."""
    from lfo.models.ranking import Graded

    lo, hi = scale
    return [Graded(r.demo, tuple(10.0 * (g - lo) / (hi - lo) for _, g in r.grades)) for r in ratings]


def run_grades_feedback(ratings_path: Path, action: str, artifacts: Path, *, data: str | None = None,
                        epochs: int = EPOCHS, lr: float = LR, rank_weight: float = RANK_WEIGHT,
                        point_weight: float = POINT_WEIGHT, full_at: float = FULL_AT,
                        success: tuple[float, float] | None = None, seed: int = 0,
                        guard: float | None = GUARD, guard_watch: int = GUARD_WATCH, render: bool = False,
                        render_options: dict | None = None, progress_bar: bool = True) -> GradesFeedback:
    """The update (see the module docstring); every input is checked before the model is loaded."""
    from lfo.core.ratings import load_ratings

    ratings = load_ratings(ratings_path)
    mine = ratings.of(action)
    progress_root = artifacts / "progress"
    if not progress_root.is_dir():
        raise InputError(f"no progress model at {progress_root}; run `python -m lfo.train task={action}` first")
    data = training_data(artifacts, data)
    t0 = time.perf_counter()
    from lfo.evaluate.grades import rating_rows, table
    from lfo.models import persistence
    from lfo.models.progress import ProgressModel
    from lfo.models.update import save_next_version
    from lfo.pipeline.train import load_demonstrations
    from lfo.utils.atomic import write_json

    model_dir = persistence.latest_model_dir(progress_root)
    model = ProgressModel.load(model_dir)
    replay, test = split_replay(artifacts, load_demonstrations(data, seed)[1].demos)
    demos = [r.demo for r in mine]
    before = table(rating_rows(mine, model.final_progress(demos)), seed)
    held_before = held_out_figures(model, test)
    hist = guarded_update(model, graded(mine, ratings.scale), replay, guard=guard, epochs=epochs, lr=lr,
                          rank_weight=rank_weight, point_weight=point_weight, full_at=full_at, success=success,
                          watch_every=guard_watch, seed=seed, progress_bar=progress_bar)
    after = table(rating_rows(mine, model.final_progress(demos)), seed)
    held_after = held_out_figures(model, test)
    parent = model.version
    folder = save_next_version(model, model_dir, progress_root, hist, ratings=str(Path(ratings_path).resolve()),
                               rated=len(mine), replay=len(replay))
    tag = model.version
    seconds = time.perf_counter() - t0
    write_json(folder / "feedback.json", {"format": "lfo.grades-feedback/1", "action": model.action,
                                          "parent": parent, "version": tag, "ratings": len(mine),
                                          "settings": {"epochs": epochs, "lr": lr, "rank_weight": rank_weight,
                                                       "point_weight": point_weight, "full_at": full_at,
                                                       "success": list(success) if success else None, "seed": seed,
                                                       "guard": guard, "guard_watch": guard_watch},
                                          "guard": hist.get("guard"),
                                          "in_sample": {"before": before, "after": after},
                                          "held_out": {"takes": len(test), "before": held_before, "after": held_after},
                                          "seconds": seconds})
    out = GradesFeedback(str(parent), tag, folder, len(mine), before, after, seconds, held_before, held_after)
    if render:
        out.clips_dir = _render(mine, model, artifacts, tag, seed, render_options or {}, progress_bar)
    return out


def _render(ratings, model, artifacts: Path, version: str, seed: int, opts: dict, progress_bar: bool) -> Path:
    """Re-perform the rated layouts with the new model and render them (what raters would grade next)."""
    import numpy as np

    from lfo.core.layouts import Layout
    from lfo.pipeline.perform import perform_layouts
    from lfo.pipeline.render import render_batch
    from lfo.sim2d import Table

    demos = [r.demo for r in ratings]
    table = Table(tuple(demos[0].table), float(demos[0].block_size))
    layouts = [Layout(np.asarray(d.start, dtype=float), d.moving) for d in demos]
    performed = perform_layouts(model.action, opts.get("agent", "greedy_continuous"), dict(opts.get("params") or {}),
                                layouts, table, model, seed, opts.get("time_budget", 5.0), None,
                                artifacts / "policies", progress_bar=progress_bar)
    out = artifacts / f"clips-{version}"
    render_batch(model.action, out, performed, model, version, opts.get("view", "topdown"), opts.get("inset", True),
                 opts.get("sim", "2d"), opts.get("width", 640), opts.get("height", 480), progress_bar=progress_bar)
    return out
