"""Helpers for the ``score`` and ``classify`` entry points: action aliases and model folders."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Sequence

from lfo.core.actions import ACTIONS, parse_action
from lfo.models.persistence import CONFIG, latest_model_dir
from lfo.utils.errors import InputError


def canonical_task_argv(argv: Sequence[str]) -> list[str]:
    """Rewrite ``task=<alias>`` (toward, next, ...) to the canonical option name Hydra knows.

    Raises InputError listing the actions for an unknown one.
    """
    out = []
    for a in argv:
        if a.startswith("task="):
            a = "task=" + parse_action(a.split("=", 1)[1])
        out.append(a)
    return out


def run_task_command(config_name: str, main) -> int:
    """``run_command`` for a command with ``task=``: aliases (toward, next) become the canonical action."""
    from lfo.utils.cli import fail, run_command

    try:
        argv = canonical_task_argv(sys.argv[1:])
    except InputError as exc:
        fail(str(exc))
    return run_command(config_name, main, argv)


def task_action(cfg) -> str | None:
    """The canonical action of the composed ``task`` group, or None when none was chosen."""
    task = cfg.get("task") if hasattr(cfg, "get") else None
    if task is None:
        return None
    return parse_action(task.get("action") or task.get("name"))


def user_path(value) -> Path:
    """A path the user typed, relative to their working directory."""
    return Path(str(value)).expanduser().resolve()


def model_folder(kind: str, action: str | None, artifacts, model) -> Path:
    """The folder of the ``kind`` model ("progress" or "classifier") to load.

    ``model`` wins; else ``<artifacts>/<kind>``; else ``artifacts/<action>/<kind>``; for the
    classifier without an action, the newest ``artifacts/*/classifier``. A folder holding
    ``v*/`` updates resolves to its newest version.
    """
    if model:
        folder = user_path(model)
    elif artifacts:
        base = user_path(artifacts)
        folder = base if (base / CONFIG).is_file() else base / kind
    elif action:
        folder = user_path("artifacts") / action / kind
    else:
        found = [user_path("artifacts") / a / kind for a in ACTIONS if (user_path("artifacts") / a / kind / CONFIG).is_file()]
        if not found:
            raise InputError(f"no trained {kind} under artifacts/*/{kind}; train one (python -m lfo.train task=<action> "
                             f"stage=models) or pass artifacts=DIR")
        folder = max(found, key=lambda p: (p / CONFIG).stat().st_mtime)
    if not folder.exists():
        raise InputError(f"no {kind} model here; train one with python -m lfo.train task=<action> stage=models "
                         f"or pass artifacts=DIR", folder)
    return latest_model_dir(folder)
