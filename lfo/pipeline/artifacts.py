"""Where a task's models, reports and clips live: one rule for every command.

``artifacts=DIR`` if given, else ``artifacts/<task>/`` under the directory the command ran
from (``artifacts/multirun/<task>-seed<seed>/`` for a job of a ``-m`` sweep). ``perform``,
``score``, ``classify``, ``render`` and ``feedback`` read what ``train`` wrote there.
"""

from __future__ import annotations

import contextlib
import os
import shutil
from pathlib import Path

from lfo.core.actions import ACTIONS
from lfo.utils.errors import InputError

ROOT = Path("artifacts")


def artifacts_dir(artifacts: str | None, task: str, *, seed: int | None = None, multirun: bool = False) -> Path:
    """The artifacts folder of ``task``, as the user would type it (relative paths stay relative).

    Args:
        artifacts: the ``artifacts=`` override (None or "" for the default).
        task: the task's folder name (the canonical action, or ``events``).
        seed: the job's seed, for a sweep's per-job folder.
        multirun: whether the command runs as one job of a ``-m`` sweep.
    """
    if artifacts:
        return Path(str(artifacts)).expanduser()
    return ROOT / (f"multirun/{task}-seed{seed}" if multirun else task)


def model_folder(kind: str, action: str | None, artifacts, model, version: str | None = None) -> Path:
    """The folder of the ``kind`` model ("progress" or "classifier") to load.

    ``model`` wins; else ``<artifacts>/<kind>`` (or ``artifacts`` itself if it is a model folder);
    else ``artifacts/<action>/<kind>``; for the classifier without an action, the newest
    ``artifacts/*/classifier``. A folder holding ``v*/`` updates resolves to its newest version, or
    to ``version`` (``v1``) when given.
    """
    from lfo.models.persistence import CONFIG, version_dir  # torch: only once a model is wanted

    if model:
        folder = Path(str(model)).expanduser().resolve()
    elif artifacts or action:
        base = artifacts_dir(artifacts, str(action)).resolve()
        folder = base if (base / CONFIG).is_file() else base / kind
    else:
        found = [(ROOT / a / kind).resolve() for a in ACTIONS if (ROOT / a / kind / CONFIG).is_file()]
        if not found:
            raise InputError(f"no trained {kind} under artifacts/*/{kind}; train one (python -m lfo.train task=<action> "
                             f"stage=models) or pass artifacts=DIR")
        folder = max(found, key=lambda p: (p / CONFIG).stat().st_mtime)
    if not folder.exists():
        raise InputError(f"no {kind} model here; train one with python -m lfo.train task=<action> stage=models "
                         f"or pass artifacts=DIR", folder)
    found = version_dir(folder, version)
    from lfo.utils.weights_file import check_weights_file  # a bad model.pt refused before torch loads

    if (found / "model.pt").is_file():
        check_weights_file(found / "model.pt")
    return found


def staging_dir(out: Path) -> Path:
    """Where :func:`staged` builds ``out`` (a folder beside it, hidden)."""
    out = Path(out)
    return out.parent / f".{out.name}.partial"


@contextlib.contextmanager
def staged(out: Path):
    """Build ``out`` in a staging folder beside it and rename it into place only when the block ends well.

    A sweep job killed mid-way (its Ray worker died and it is retried, or Ctrl-C cancelled it)
    leaves a ``.<name>.partial`` folder, never a half-written ``out``; the next attempt starts the
    staging folder afresh. What ``out`` held before is hard-linked in first, so ``stage=agents``
    finds the models an earlier ``stage=models`` wrote (every artifact is written to a temporary
    file and renamed, so a link is never written through).
    """
    out = Path(out)
    work = staging_dir(out)
    shutil.rmtree(work, ignore_errors=True)
    if out.is_dir():
        shutil.copytree(out, work, copy_function=os.link)
    else:
        work.mkdir(parents=True)
    try:
        yield work
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
    old = out.parent / f".{out.name}.old"
    shutil.rmtree(old, ignore_errors=True)
    if out.exists():
        out.rename(old)
    work.rename(out)
    shutil.rmtree(old, ignore_errors=True)
