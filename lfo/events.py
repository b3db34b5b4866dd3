"""``python -m lfo.events path=DIR_OR_FILE out=FILE [artifacts=artifacts/events]``.

Predicts the slot labels (``Subject, Theme, Object, Verb, Prep``, in the data's own vocabulary)
of every labelled window of ``ecat_learning`` XML files with the model that
``python -m lfo.train pipeline=events`` trained, and writes a JSON list of
``{"file", "session", "start", "end", "slots": {...}}``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from omegaconf import DictConfig

from lfo.capture.ecat_learning import SLOTS, read_sessions
from lfo.pipeline.commands import run_command
from lfo.utils.atomic import write_json
from lfo.utils.errors import InputError


def _resolve(p: str) -> Path:
    path = Path(str(p)).expanduser()
    return path if path.is_absolute() else Path.cwd() / path


def predict_path(path: str | Path, model, decoder: str | None = None) -> list[dict]:
    """Predictions for every labelled window under ``path`` (file or folder)."""
    sessions = [s for s in read_sessions(path) if s.events]
    hp = model.hp
    from lfo.models.events import make_windows  # torch: once the inputs are checked

    w = make_windows(sessions, model.feature_set, hp.context, hp.steps, session_steps=hp.session_steps)
    pred = model.predict(w, decoder)
    return [{"file": w.file[i], "session": w.name[i], "start": int(w.start[i]), "end": int(w.end[i]),
             "slots": dict(zip(SLOTS, map(str, pred[i])))} for i in range(len(pred))]


def main(cfg: DictConfig) -> int:
    """Load the model, predict, write (or print) the JSON list."""
    if cfg.get("path") in (None, ""):
        raise InputError("path=DIR_OR_FILE is required (ecat_learning XML file or folder)")
    from lfo.models.events import EventModel  # torch: once the inputs are checked

    model = EventModel.load(_resolve(cfg.artifacts) / "model")
    rows = predict_path(_resolve(cfg.path), model, cfg.get("decoder"))
    if cfg.get("out"):
        out = _resolve(cfg.out)
        write_json(out, rows, indent=None)
        print(f"wrote {len(rows)} window predictions to {out}", file=sys.stderr)
    else:
        sys.stdout.write(json.dumps(rows) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(run_command("events", main))
