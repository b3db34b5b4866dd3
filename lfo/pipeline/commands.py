"""Helpers of the entry points that take ``task=``: action aliases and paths the user typed."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Sequence

from lfo.core.actions import parse_action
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
