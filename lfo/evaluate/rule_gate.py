"""The classifier's answer kept to the actions a take performs at least in part, by their rules.

A classifier trained on one performer learns that person's look of an action: the shared
performer's "next to" takes end close and square to the other cube, so a push *to* a cube by
someone else that ends close reads as "next to" although it ends askew or a block size off. The
rules of :mod:`lfo.evaluate.rules` say what each action is in geometry, for anyone. So the
posterior is gated by them: an action whose rule grades the take 0 (not even partly performed)
gets probability 0, and the rest is renormalised. A take that no action's rule credits (an idle
or unfinished one) keeps its posterior, and "none" is never gated. The gate only removes
actions, so a take the classifier named rightly stays right whenever its own action's rule
credits it.

``model.classifier.rule_gate`` (default true) records the choice in the classifier's
``model.json``; one saved without the key is read ungated, as it was measured.
"""

from __future__ import annotations

import numpy as np

from lfo.core.actions import ACTIONS
from lfo.core.demonstration import Demonstration
from lfo.evaluate.rules import evaluate


def grades_by_action(demos: list[Demonstration]) -> np.ndarray:
    """(N, 5) each take's rule grade (0, 0.5 or 1) for every action of :data:`ACTIONS`."""
    return np.array([[evaluate(d, a) for a in ACTIONS] for d in demos], dtype=float).reshape(len(demos), len(ACTIONS))


def gate(proba: np.ndarray, grades: np.ndarray, classes: tuple[str, ...]) -> np.ndarray:
    """``proba`` (N, C) over ``classes`` with each action its take's rule grades 0 set to 0 and the
    rows renormalised; a row whose every action is graded 0, or whose kept mass is 0, is returned as it was."""
    proba = np.asarray(proba, dtype=float)
    cols = [classes.index(a) for a in ACTIONS]
    credited = grades > 0
    keep = np.ones_like(proba, dtype=bool)
    keep[:, cols] = credited
    out = np.where(keep, proba, 0.0)
    mass = out.sum(1, keepdims=True)
    use = credited.any(1, keepdims=True) & (mass > 0)
    return np.where(use, out / np.where(mass > 0, mass, 1.0), proba)


def applies(classifier) -> bool:
    """Whether ``classifier`` was trained to be read through the gate (its ``hyper["rule_gate"]``)."""
    return bool(getattr(classifier, "hyper", {}).get("rule_gate", False))


def posterior(classifier, demos: list[Demonstration]) -> np.ndarray:
    """The classifier's probabilities (N, 6), gated by the rules where its ``hyper`` asks for it."""
    return gated(classifier, demos, classifier.predict_proba(demos))


def gated(classifier, demos: list[Demonstration], proba: np.ndarray, grades: np.ndarray | None = None) -> np.ndarray:
    """:func:`posterior` from the classifier's raw ``proba`` of ``demos`` (computed once where both are
    reported); ``grades``: their :func:`grades_by_action`, where the caller already has them."""
    if not applies(classifier) or not len(demos):
        return proba
    return gate(proba, grades_by_action(demos) if grades is None else grades, tuple(classifier.classes))
