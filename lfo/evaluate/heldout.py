"""Held-out figures of the progress models and the classifier, as ``metrics.json`` keeps them.

Measured on demonstrations no model saw in training. Every figure of a progress model sits
beside the ids of the demonstrations it comes from and the project's rule grade of each
(:func:`rule_grades`), so that a miss can be told from a capture that does not show its action.
"""

from __future__ import annotations

import numpy as np

from lfo.core.actions import ACTIONS
from lfo.core.demonstration import Demonstration
from lfo.evaluate.metrics import auc, spearman, voc
from lfo.evaluate.rule_gate import applies, gated, grades_by_action
from lfo.evaluate.rules import evaluate
from lfo.models.classifier import confusion_matrix
from lfo.models.datasets import CLASSES, ramp, span_frames
from lfo.utils.errors import InputError

#: The targets on held-out demonstrations.
TARGETS = {"spearman_median": 0.9, "final_ge_0.8_fraction": 0.9, "auc_other": 0.95, "auc_reversed": 0.95,
           "classifier_accuracy": 0.95, "train_seconds": 120.0}


def demo_id(d: Demonstration) -> str:
    """``<session>#<annotation>``: how metrics name a captured demonstration."""
    src = d.source or {}
    return f"{src.get('session', '?')}#{src.get('annotation', '?')}"


def reversed_demo(d: Demonstration) -> Demonstration:
    """The demonstration played backwards (its span mirrored), for the separation metric."""
    poses = d.poses()[::-1].copy()
    return Demonstration(start=poses[0].copy(), action=d.action, block_size=d.block_size, table=d.table,
                         moving=d.moving, frames=poses, fps=d.fps, names=d.names)


def rule_grades(demos: list[Demonstration]) -> list[float]:
    """Each demonstration's grade for its own action by the project's rule (0, 0.5 or 1).

    Why: some captures do not show their labelled action in full (a mover that does not move,
    footprints that overlap); metrics.json keeps the grade beside each held-out figure so that
    a miss can be told apart from a capture that a right model should score low.
    """
    return [float(evaluate(d, d.action)) for d in demos]


def ramp_correlation(progress: np.ndarray, d: Demonstration) -> float:
    """Spearman's rho of a progress curve against the demonstration's true ramp; 0 where a side
    never changes (a flat curve has no order to agree with)."""
    rho = spearman(progress, ramp(len(progress), *span_frames(d, len(progress))))
    return 0.0 if rho != rho else rho


def progress_metrics(model, test: list[Demonstration]) -> dict:
    """Held-out figures of one progress model (own-action demos vs others and reversed)."""
    own = [d for d in test if d.action == model.action]
    other = [d for d in test if d.action != model.action]
    if not own:
        raise InputError(f"no held-out demonstrations of {model.action!r}: need at least two of each action")
    curves = model.progress(own)
    rhos = [ramp_correlation(p, d) for p, d in zip(curves, own)]
    f_own = np.array([p[-1] for p in curves])
    f_other = model.final_progress(other) if other else np.zeros(0)
    f_rev = model.final_progress([reversed_demo(d) for d in own])
    grades = np.array(rule_grades(own))
    vocs = [voc(p) for p in curves]
    vocs = [v for v in vocs if v == v]
    not_performing = [d for d in other if evaluate(d, model.action) < 1.0]
    f_fail = model.final_progress(not_performing) if not_performing else np.zeros(0)
    f_done = f_own[grades >= 1]
    return {
        "n_own": len(own), "n_other": len(other),
        "spearman_median": float(np.median(rhos)), "spearman": [round(r, 4) for r in rhos],
        # VOC: progress against frame order along each whole take; a curve that only rises games
        # it, so the gap below says whether the end tells a performance from a non-performance
        "voc_median": float(np.median(vocs)) if vocs else None,
        "gap_rule": float(f_done.mean() - f_fail.mean()) if len(f_done) and len(f_fail) else None,
        "final_ge_0.8_fraction": float(np.mean(f_own >= 0.8)),
        "final_ge_0.8_fraction_rule_1": float(np.mean(f_own[grades >= 1] >= 0.8)) if np.any(grades >= 1) else None,
        "own_ids": [demo_id(d) for d in own], "own_rule_grades": grades.tolist(),
        "final_own": f_own.round(4).tolist(), "final_other_mean": float(f_other.mean()) if len(f_other) else None,
        "final_reversed": f_rev.round(4).tolist(),
        "auc_other": auc(f_own, f_other), "auc_reversed": auc(f_own, f_rev),
    }


def progress_matrix(models: dict, test: list[Demonstration]) -> dict:
    """Mean final progress: rows = true action of the held-out demo, columns = progress model."""
    rows = [a for a in ACTIONS if any(d.action == a for d in test)]
    matrix = [[float(models[c].final_progress([d for d in test if d.action == r]).mean()) for c in models] for r in rows]
    return {"rows": rows, "columns": list(models), "mean_final_progress": matrix}


def classifier_metrics(clf, test: list[Demonstration]) -> dict:
    """Held-out accuracy (6-way with "none", 5-way, on captures the rule grades 1), the errors one
    by one with their rule grade, and the confusion matrix."""
    known = [d for d in test if d.action in ACTIONS]
    raw = clf.predict_proba(known)
    true = [ACTIONS.index(d.action) for d in known]
    by_action = grades_by_action(known)
    proba = gated(clf, known, raw, by_action)  # the rule gate, where the classifier was trained with it
    pred = proba.argmax(1)
    pred5 = proba[:, : len(ACTIONS)].argmax(1)
    right = pred == np.array(true)
    grades = by_action[np.arange(len(known)), true]  # each take's grade for its own action
    return {
        "classes": list(CLASSES), "n_test": len(known),
        "accuracy": float(np.mean(right)) if known else None,
        "accuracy_5way": float(np.mean(pred5 == np.array(true))) if known else None,
        "accuracy_rule_1": float(np.mean(right[grades >= 1])) if np.any(grades >= 1) else None,
        "rule_gate": applies(clf),
        "accuracy_ungated": float(np.mean(raw.argmax(1) == np.array(true))) if known else None,
        "errors": [{"id": demo_id(d), "true": d.action, "predicted": CLASSES[k], "probability": round(float(p[k]), 4),
                    "rule_grade": g} for d, k, p, g, ok in zip(known, pred, proba, grades.tolist(), right) if not ok],
        "confusion": confusion_matrix(true, pred).tolist(),
    }


def targets(metrics: dict, action: str) -> dict:
    """Each target for the task's action: {name: {"value", "target", "met"}}."""
    p = metrics["progress"][action]
    vals = {"spearman_median": p["spearman_median"], "final_ge_0.8_fraction": p["final_ge_0.8_fraction"],
            "auc_other": p["auc_other"], "auc_reversed": p["auc_reversed"],
            "classifier_accuracy": metrics["classifier"]["accuracy"], "train_seconds": p["train_seconds"]}
    out = {}
    for k, v in vals.items():
        t = TARGETS[k]
        met = None if v is None or v != v else (v <= t if k == "train_seconds" else v >= t)
        out[k] = {"value": v, "target": t, "met": met}
    return out
