"""Model folders: ``model.pt`` (a torch state dict) + ``model.json`` (everything else, plain data).

No pickles: weights load with ``torch.load(weights_only=True)``; the configuration, feature
layout, normalisation, version and format are JSON. Both files are written atomically (the
JSON last, so a folder with a ``model.json`` always has its weights). Loading checks the format,
the feature layout (:mod:`lfo.models.encoding`) and every tensor's name and shape, and says what
mismatched.

Versions are ``"v1"``, ``"v2"``, ...: :func:`next_version_dir` picks the next free folder for an
update, and :func:`latest_model_dir` resolves a folder that holds ``v*/`` updates to the newest.
"""

from __future__ import annotations

import io
import json
import os
import re
from pathlib import Path
from typing import TYPE_CHECKING

from lfo.core import limits
from lfo.utils import atomic
from lfo.utils.errors import InputError

if TYPE_CHECKING:
    import torch

WEIGHTS = "model.pt"
CONFIG = "model.json"
_VERSION = re.compile(r"^v(\d+)$")


def save_model(folder: str | os.PathLike, state_dict: dict, config: dict) -> Path:
    """Write ``state_dict`` and ``config`` into ``folder`` atomically; return the folder."""
    import torch

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    torch.save({k: v.detach().cpu() for k, v in state_dict.items()}, buf)
    atomic.write_bytes(folder / WEIGHTS, buf.getvalue())
    atomic.write_json(folder / CONFIG, config)
    return folder


def load_model(folder: str | os.PathLike, expected_format: str) -> tuple[dict, dict]:
    """Read (state_dict, config) from a model folder; InputError on a missing file or wrong format."""
    folder = Path(folder)
    cfg_path, w_path = folder / CONFIG, folder / WEIGHTS
    if not cfg_path.is_file():
        raise InputError(f"not a model folder (no {CONFIG}; train one with python -m lfo.train stage=models)", folder)
    config = limits.read_json(cfg_path)
    fmt = config.get("format") if isinstance(config, dict) else None
    if fmt != expected_format:
        raise InputError(f"model format {fmt!r}, expected {expected_format!r}", cfg_path)
    if not w_path.is_file():
        raise InputError(f"model weights {WEIGHTS} missing beside {CONFIG}", folder)
    from lfo.utils.weights_file import check_weights_file

    check_weights_file(w_path)  # a mapping of finite tensors, checked before torch is imported
    import torch

    try:
        state = torch.load(w_path, map_location="cpu", weights_only=True)
    except Exception as exc:  # torch raises many types for corrupt files
        raise InputError(f"unreadable weights: {str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__}",
                         w_path) from None
    return state, config


def load_state_checked(module: torch.nn.Module, state: dict, where: str | os.PathLike) -> None:
    """Load ``state`` into ``module``; InputError naming missing, unexpected or mis-shaped tensors."""
    own = module.state_dict()
    missing = sorted(set(own) - set(state))
    extra = sorted(set(state) - set(own))
    shapes = [f"{k}: model file {tuple(state[k].shape)} vs config {tuple(own[k].shape)}"
              for k in own if k in state and tuple(state[k].shape) != tuple(own[k].shape)]
    if missing or extra or shapes:
        parts = []
        if missing:
            parts.append(f"missing tensors {missing[:4]}")
        if extra:
            parts.append(f"unexpected tensors {extra[:4]}")
        if shapes:
            parts.append("shape mismatch " + "; ".join(shapes[:3]))
        raise InputError("weights do not match model.json: " + ", ".join(parts), where)
    module.load_state_dict(state)


def version_number(version: str | int | None) -> int:
    """1 for "v1" (or 1); 0 for None."""
    if version is None:
        return 0
    if isinstance(version, int):
        return version
    m = _VERSION.match(str(version))
    if not m:
        raise InputError(f"model version {version!r} is not of the form v<N>")
    return int(m.group(1))


def next_version_dir(out_root: str | os.PathLike, current: str | int | None) -> tuple[Path, str]:
    """The first ``out_root/v<N>`` with N above ``current`` and above every existing ``v*`` there."""
    out_root = Path(out_root)
    n = version_number(current)
    if out_root.is_dir():
        for p in out_root.iterdir():
            m = _VERSION.match(p.name)
            if m and p.is_dir():
                n = max(n, int(m.group(1)))
    tag = f"v{n + 1}"
    return out_root / tag, tag


def version_dir(folder: str | os.PathLike, version: str | None) -> Path:
    """The model of ``version`` in ``folder`` (the folder's own model or its ``v<N>/``), or the
    newest one when ``version`` is None; InputError listing the versions there otherwise."""
    folder = Path(folder)
    if version is None:
        return latest_model_dir(folder)
    tag = str(version) if str(version).startswith("v") else f"v{version}"
    own = _read_version(folder) if (folder / CONFIG).is_file() else None
    if own is not None and f"v{version_number(own)}" == tag:
        return folder
    if (folder / tag / CONFIG).is_file():
        return folder / tag
    have = {f"v{version_number(own)}"} if own is not None else set()
    if folder.is_dir():
        have |= {p.name for p in folder.iterdir() if _VERSION.match(p.name) and (p / CONFIG).is_file()}
    have = sorted(have, key=version_number)
    raise InputError(f"no model version {tag} (versions here: {', '.join(have) or 'none'})", folder)


def latest_model_dir(folder: str | os.PathLike) -> Path:
    """``folder`` itself, or its newest ``v<N>/`` sub-folder holding a model (updates live there)."""
    folder = Path(folder)
    best, best_n = None, -1
    if folder.is_dir():
        for p in folder.iterdir():
            m = _VERSION.match(p.name)
            if m and (p / CONFIG).is_file() and int(m.group(1)) > best_n:
                best, best_n = p, int(m.group(1))
    if best is not None:
        own = version_number(_read_version(folder)) if (folder / CONFIG).is_file() else -1
        if best_n > own:
            return best
    return folder


def _read_version(folder: Path):
    try:
        return json.loads((folder / CONFIG).read_text(encoding="utf-8")).get("version")
    except (OSError, json.JSONDecodeError, AttributeError):
        return None
