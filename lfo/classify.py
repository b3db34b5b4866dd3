"""``python -m lfo.classify trajectories=FILE [artifacts=DIR]``: which action each trajectory shows.

Prints (or writes to ``out``) ``{"format": "lfo.classes/1", "classes": [...], "predictions":
[{"index", "action", "probabilities": {class: p}}]}`` with classes = the five actions + "none".
Captured (frames) and performed (steps) trajectories are both accepted.
"""

from __future__ import annotations

from lfo.core.demonstration import load_trajectories
from lfo.pipeline.artifacts import model_folder
from lfo.pipeline.commands import run_task_command, task_action, user_path
from lfo.utils.cli import emit_json
from lfo.utils.errors import InputError

FORMAT = "lfo.classes/1"


def main(cfg) -> int:
    demos = load_trajectories(user_path(cfg.trajectories))
    if not demos:
        raise InputError("no trajectories in the file", user_path(cfg.trajectories))
    from lfo.models.classifier import ActionClassifier  # torch: imported once the inputs are checked

    clf = ActionClassifier.load(model_folder("classifier", task_action(cfg), cfg.get("artifacts"), cfg.get("model")))
    from lfo.evaluate.rule_gate import applies, posterior

    proba = posterior(clf, demos)
    preds = [{"index": i, "action": clf.classes[int(p.argmax())],
              "probabilities": {c: round(float(v), 6) for c, v in zip(clf.classes, p)}} for i, p in enumerate(proba)]
    result = {"format": FORMAT, "classes": list(clf.classes), "model_version": clf.version,
              "rule_gate": applies(clf), "predictions": preds}
    emit_json(result, cfg.get("out"))
    return 0


if __name__ == "__main__":
    raise SystemExit(run_task_command("classify", main))
