"""``python -m lfo.score task=around trajectories=FILE [out=FILE] [artifacts=DIR]`` -> lfo.scores/1.

Scores every trajectory of the file with the action's progress model (``artifacts/<action>/
progress``, its newest ``v*/`` update if there is one). Performed trajectories (steps) are
interpolated to frames at the model's speed; ``progress`` lists the value after each step.
Captured trajectories (frames, no steps) list the value at every frame.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from lfo.core.demonstration import Demonstration, load_trajectories
from lfo.pipeline.artifacts import model_folder
from lfo.pipeline.commands import run_task_command, task_action, user_path
from lfo.utils.cli import emit_json
from lfo.utils.errors import InputError

if TYPE_CHECKING:
    from lfo.models.progress import ProgressModel

FORMAT = "lfo.scores/1"


def score_demos(model: "ProgressModel", demos: list[Demonstration]) -> dict:
    """The lfo.scores/1 object for ``demos`` under ``model``."""
    scores = []
    for i, (d, p) in enumerate(zip(demos, model.progress(demos))):
        if d.steps and (d.frames is None or not len(d.frames)):
            values = [float(p[k]) for k in d.step_frame_ends(speed=model.speed)]
        else:
            values = [float(v) for v in p]
        scores.append({"index": i, "final_progress": round(float(p[-1]), 6), "progress": [round(v, 6) for v in values]})
    return {"format": FORMAT, "action": model.action, "model_version": model.version, "scores": scores}


def main(cfg) -> int:
    action = task_action(cfg)
    demos = load_trajectories(user_path(cfg.trajectories))
    if not demos:
        raise InputError("no trajectories in the file", user_path(cfg.trajectories))
    folder = model_folder("progress", action, cfg.get("artifacts"), cfg.get("model"), cfg.get("version"))
    from lfo.models.progress import ProgressModel  # torch: imported once the inputs (weights too) are checked

    model = ProgressModel.load(folder)
    if model.action != action:
        raise InputError(f"the model scores {model.action!r}, not the requested {action!r}")
    result = score_demos(model, demos)
    emit_json(result, cfg.get("out"))
    return 0


if __name__ == "__main__":
    raise SystemExit(run_task_command("score", main))
