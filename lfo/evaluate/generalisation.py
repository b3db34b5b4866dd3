"""Do the models hold up on people and recordings they never saw? One table of the protocol's sets.

Every captured demonstration in ``../shared/data/ecat`` is one performer's, so a split by
demonstration (the *in-performer* set) says little about another person. The nearest honest
substitutes this project can measure itself:

- *cross-session*: an action's takes of one session held out, the models trained on its other
  session (closer ``Session1`` <-> ``Session3``);
- *cross-recording*: the 15-class recordings' "to" / "from" / "past" takes, other people in other
  manners (:mod:`lfo.capture.recordings`), as closer / away / past;
- *synthetic-style*: scripted performers far from the shared one (:data:`lfo.synth.performer.STYLES`).

For each set: per action, the share of its own takes whose final progress is >= 0.8 and the ROC
AUC of its own takes' final progress against the set's other takes', and the classifier's
accuracy over the set (strictly by the label, and counting as right an action the take also
performs by that action's rule). :func:`figures` computes one row, :func:`table` prints them.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np

from lfo.core.actions import ACTIONS
from lfo.core.demonstration import Demonstration
from lfo.evaluate.metrics import auc, voc
from lfo.evaluate.rule_gate import gated, grades_by_action

#: The rows of the table, in order.
SETS = ("in-performer", "cross-session", "cross-recording", "synthetic-style")
#: The targets on the substitutes (the issue's): final >= 0.8 on own takes, AUC own vs other, classifier.
TARGETS = {"final_ge_0.8": 0.8, "auc_other": 0.95, "classifier": 0.90}


def figures(models: dict, classifier, demos: list[Demonstration]) -> dict:
    """One set's figures: ``{"n", "actions": {action: {"n_own", "final_ge_0.8", "auc_other"}},
    "classifier": {"n", "accuracy", "errors"}}`` (actions without a model or without own takes left out)."""
    demos = [d for d in demos if d.action in ACTIONS]
    out: dict = {"n": len(demos), "actions": {}, "classifier": None}
    grades = grades_by_action(demos)  # (N, 5): each take's rule grade for every action, read by all below
    labels = np.array([d.action for d in demos])
    for action, model in models.items():
        is_own = labels == action
        own = [d for d, o in zip(demos, is_own) if o]
        if not own:
            continue
        other = [d for d, o in zip(demos, is_own) if not o]
        column = grades[:, ACTIONS.index(action)]
        curves = model.progress(own)
        f_own = np.array([c[-1] for c in curves])
        vocs = [v for v in (voc(c) for c in curves) if v == v]
        f_other = model.final_progress(other) if other else np.zeros(0)
        value = auc(f_own, f_other)
        performs = column[~is_own] >= 1.0
        rule_value = auc(f_own, f_other[~performs]) if (~performs).any() else float("nan")
        graded_1 = column[is_own] >= 1.0
        out["actions"][action] = {"n_own": len(own), "n_other": len(other),
                                  "final_ge_0.8": float(np.mean(f_own >= 0.8)),
                                  "n_own_rule_1": int(graded_1.sum()),
                                  "final_ge_0.8_rule_1": float(np.mean(f_own[graded_1] >= 0.8)) if graded_1.any() else None,
                                  "auc_other": None if value != value else float(value),
                                  "n_other_performing": int(performs.sum()),
                                  "auc_other_rule": None if rule_value != rule_value else float(rule_value),
                                  "voc_median": float(np.median(vocs)) if vocs else None}
    if classifier is not None and demos:
        raw = classifier.predict_proba(demos)
        proba = gated(classifier, demos, raw, grades)
        pred = [classifier.classes[int(k)] for k in proba.argmax(1)]
        wrong = defaultdict(int)
        for d, p in zip(demos, pred):
            if p != d.action:
                wrong[f"{d.action}->{p}"] += 1
        consistent = [p == d.action or (p in ACTIONS and g[ACTIONS.index(p)] >= 1.0)
                      for d, p, g in zip(demos, pred, grades)]
        out["classifier"] = {"n": len(demos), "accuracy": float(np.mean([p == d.action for d, p in zip(demos, pred)])),
                             "rule_consistent": float(np.mean(consistent)),
                             "ungated": float(np.mean([classifier.classes[int(k)] == d.action
                                                       for d, k in zip(demos, raw.argmax(1))])),
                             "errors": dict(sorted(wrong.items(), key=lambda kv: -kv[1]))}
    return out


def merge(rows: list[dict]) -> dict:
    """Several folds' figures as one (counts summed, fractions weighted by their counts)."""
    out: dict = {"n": sum(r["n"] for r in rows), "actions": {}, "classifier": None}
    actions = {a for r in rows for a in r["actions"]}
    for a in actions:
        parts = [r["actions"][a] for r in rows if a in r["actions"]]
        n = sum(p["n_own"] for p in parts)
        out["actions"][a] = {"n_own": n, "n_other": sum(p["n_other"] for p in parts),
                             "final_ge_0.8": sum(p["final_ge_0.8"] * p["n_own"] for p in parts) / n,
                             "n_own_rule_1": sum(p.get("n_own_rule_1", 0) for p in parts),
                             "final_ge_0.8_rule_1": _weighted(parts, "final_ge_0.8_rule_1", "n_own_rule_1"),
                             "auc_other": _weighted(parts, "auc_other"),
                             "n_other_performing": sum(p.get("n_other_performing", 0) for p in parts),
                             "auc_other_rule": _weighted(parts, "auc_other_rule"),
                             "voc_median": _weighted(parts, "voc_median")}
    clf = [r["classifier"] for r in rows if r["classifier"]]
    if clf:
        n = sum(c["n"] for c in clf)
        errors: dict = defaultdict(int)
        for c in clf:
            for k, v in c["errors"].items():
                errors[k] += v
        out["classifier"] = {"n": n, "accuracy": sum(c["accuracy"] * c["n"] for c in clf) / n,
                             "rule_consistent": sum(c.get("rule_consistent", c["accuracy"]) * c["n"] for c in clf) / n,
                             "ungated": sum(c.get("ungated", c["accuracy"]) * c["n"] for c in clf) / n,
                             "errors": dict(sorted(errors.items(), key=lambda kv: -kv[1]))}
    return out


def _weighted(parts: list[dict], key: str, count: str = "n_own") -> float | None:
    """The mean of ``key`` over the parts that have it, weighted by their ``count`` (their own takes)."""
    values = [(p[key], p[count]) for p in parts if p.get(key) is not None]
    return sum(v * w for v, w in values) / sum(w for _, w in values) if values else None


def session_folds(demos: list[Demonstration], action: str) -> list[tuple[str, str]]:
    """(held-out session, training session) pairs for ``action``: each of its sessions held out in
    turn while another trains (only actions captured in two or more sessions have any)."""
    sessions = sorted({(d.source or {}).get("session") for d in demos if d.action == action} - {None})
    return [(s, next(o for o in sessions if o != s)) for s in sessions] if len(sessions) >= 2 else []


def _cell(value, target) -> str:
    if value is None:
        return "—"
    return f"{value:.2f}" + ("" if value >= target else "*")


def table(rows: dict[str, dict | str]) -> str:
    """The markdown table: a row per set, per action "final >= 0.8 / AUC own vs other", the
    classifier's accuracy; a string in place of a row's figures says why the set is missing.
    A ``*`` marks a figure under its target (:data:`TARGETS`)."""
    actions = [a for a in ACTIONS if any(isinstance(r, dict) and a in r["actions"] for r in rows.values())]
    head = "| set | takes | " + " | ".join(f"{a}: final ≥ 0.8 / AUC" for a in actions) + " | classifier: named / rule-consistent [ungated] |"
    lines = [head, "|---|---|" + "---|" * (len(actions) + 1)]
    for name in SETS:
        if name not in rows:
            continue
        r = rows[name]
        if isinstance(r, str):
            lines.append(f"| {name} | — | " + " | ".join("—" for _ in actions) + f" | {r} |")
            continue
        cells = []
        for a in actions:
            f = r["actions"].get(a)
            rule = f.get("auc_other_rule") if f else None
            beside = f" [{rule:.2f}]" if rule is not None and f["auc_other"] is not None and abs(rule - f["auc_other"]) >= 0.005 else ""
            cells.append("—" if f is None else
                         f"{_cell(f['final_ge_0.8'], TARGETS['final_ge_0.8'])} / {_cell(f['auc_other'], TARGETS['auc_other'])}"
                         f"{beside} ({f['n_own']})")
        c = r["classifier"]
        ungated = c.get("ungated") if c else None
        raw = f" [{ungated:.2f}]" if ungated is not None and abs(ungated - c["accuracy"]) >= 0.005 else ""
        clf = "—" if not c else (f"{_cell(c['accuracy'], TARGETS['classifier'])} / "
                                 f"{c.get('rule_consistent', c['accuracy']):.2f}{raw} ({c['n']})")
        lines.append(f"| {name} | {r['n']} | " + " | ".join(cells) + f" | {clf} |")
    lines.append("")
    lines.append("Per action: the share of its own takes ending at progress >= 0.8, and the ROC AUC of its own takes "
                 "against the set's other takes (own takes in brackets; in square brackets, where it differs, the AUC against "
                 "the other takes that do not perform the action by its rule, as the next-to takes perform closer); "
                 "* = under the target "
                 f"(final >= {TARGETS['final_ge_0.8']}, AUC >= {TARGETS['auc_other']}, classifier >= {TARGETS['classifier']}). "
                 "Classifier: the share of takes it names by their label, and the share where it names the label or "
                 "an action the take performs by that action's rule (a push *to* a cube that ends against it, "
                 "aligned, is also \"next to\"); in square brackets, where it differs, the share named without the "
                 "rule gate (lfo.evaluate.rule_gate: no action its rule grades 0).")
    rule_1 = _rule_1_lines(rows, actions)
    if rule_1:
        lines += ["", "Final >= 0.8 on the own takes that the action's rule grades 1 (their count), where it differs:", *rule_1]
    return "\n".join(lines) + "\n"


def _rule_1_lines(rows: dict, actions: list[str]) -> list[str]:
    """One line per set: the share of own takes ending >= 0.8 among those the rule grades 1 (a take
    the rule grades 0.5 is only partly performed, so a model may rightly end it lower)."""
    out = []
    for name in SETS:
        r = rows.get(name)
        if not isinstance(r, dict):
            continue
        cells = [f"{a} {f['final_ge_0.8_rule_1']:.2f} ({f['n_own_rule_1']})" for a in actions
                 if (f := r["actions"].get(a)) and f.get("final_ge_0.8_rule_1") is not None
                 and f.get("n_own_rule_1") != f["n_own"]]
        if cells:
            out.append(f"- {name}: " + ", ".join(cells))
    return out
