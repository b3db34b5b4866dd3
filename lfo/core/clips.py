"""``lfo.clips/1``: the manifest of rendered clips, written and read here and nowhere else.

``lfo.render``, the agents stage and the feedback loop write it beside their clips
(:func:`write_manifest`); the review app reads it (:func:`load_manifest`). The review app serves a
clip only as ``<manifest folder>/<file>`` looked up by the clip's id, so the manifest is checked
here once: ids match ``^[A-Za-z0-9._-]+$`` and are unique, every ``file`` is a plain relative
path that stays inside the manifest's folder and exists.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath
from typing import Any

from lfo.core.actions import parse_action, sentence_for
from lfo.utils import atomic
from lfo.utils.errors import InputError

FORMAT = "lfo.clips/1"
CLIP_ID = re.compile(r"^[A-Za-z0-9._-]{1,200}$")
#: The keys of a manifest entry, in the order they are written.
ENTRY_KEYS = ("id", "file", "action", "sentence", "layout", "agent", "model_version", "view", "frames", "progress",
              "evaluator", "trajectory", "diagnostic")


@dataclass(frozen=True)
class Clip:
    """One rendered clip as the review app stores it (``folder`` is absolute)."""

    id: str
    folder: str
    file: str
    action: str
    sentence: str
    layout: int | None = None
    agent: str | None = None
    model_version: str | None = None
    view: str | None = None
    frames: int | None = None
    progress: float | None = None
    evaluator: float | None = None
    trajectory: dict | None = field(default=None, compare=False)
    #: the picture shows the model's own opinion (a progress bar and value): for people studying
    #: the model, never for raters, whose grades it would bias (the review app refuses it)
    diagnostic: bool = False

    @property
    def path(self) -> Path:
        """The clip's file on disk."""
        return Path(self.folder) / self.file

    def to_json(self) -> dict:
        """The manifest entry (``file`` relative to the manifest's folder, which is not written)."""
        return {key: getattr(self, key) for key in ENTRY_KEYS}


def clip_id(*parts: object) -> str:
    """A clip id from its parts (``around``, ``003``, ``greedy-continuous``) joined by ``-``, with
    every character outside ``[A-Za-z0-9._-]`` replaced by ``-``."""
    return re.sub(r"[^A-Za-z0-9._-]", "-", "-".join(str(p) for p in parts))


def write_manifest(folder: str | os.PathLike, clips: list[Clip]) -> Path:
    """Write ``folder/manifest.json`` listing ``clips`` (atomically); return its path."""
    path = Path(folder) / "manifest.json"
    atomic.write_json(path, {"format": FORMAT, "clips": [c.to_json() for c in clips]}, indent=None)
    return path


def valid_clip_id(clip_id: str) -> bool:
    """True if ``clip_id`` is a well-formed clip id (no slashes, no ``..`` tricks possible)."""
    return bool(CLIP_ID.match(clip_id or "")) and clip_id not in (".", "..")


def resolve_manifest(path: str | os.PathLike) -> Path:
    """``path`` itself if it is a file, else ``path/manifest.json``; raise InputError if absent."""
    p = Path(path).expanduser()
    if p.is_dir():
        p = p / "manifest.json"
    if not p.is_file():
        raise InputError("no clips manifest here (expected a folder with manifest.json, or the file)", p)
    return p.resolve()


def load_manifest(path: str | os.PathLike) -> list[Clip]:
    """Parse a manifest (file or folder) into clips; raise InputError naming the bad entry."""
    mpath = resolve_manifest(path)
    try:
        obj = json.loads(mpath.read_text(encoding="utf-8-sig"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"not valid JSON ({exc})", mpath) from exc
    if not isinstance(obj, dict) or obj.get("format") != FORMAT:
        raise InputError(f"expected a JSON object with \"format\": \"{FORMAT}\"", mpath)
    entries = obj.get("clips")
    if not isinstance(entries, list) or not entries:
        raise InputError("\"clips\" must be a non-empty list", mpath)
    folder = mpath.parent
    clips, seen = [], set()
    for i, entry in enumerate(entries):
        clip = _parse_clip(entry, folder, f"clips[{i}]", mpath)
        if clip.id in seen:
            raise InputError(f"clips[{i}]: duplicate id {clip.id!r}", mpath)
        seen.add(clip.id)
        clips.append(clip)
    return clips


def _parse_clip(entry: Any, folder: Path, where: str, mpath: Path) -> Clip:
    if not isinstance(entry, dict):
        raise InputError(f"{where}: expected an object", mpath)
    cid = entry.get("id")
    if not isinstance(cid, str) or not valid_clip_id(cid):
        raise InputError(f"{where}: id {cid!r} must match ^[A-Za-z0-9._-]+$", mpath)
    file = entry.get("file")
    if not isinstance(file, str) or not _safe_relative(file):
        raise InputError(f"{where} ({cid}): file {file!r} must be a relative path inside the manifest's folder", mpath)
    target = (folder / file).resolve()
    if not target.is_relative_to(folder) or not target.is_file():
        raise InputError(f"{where} ({cid}): clip file {file!r} not found beside the manifest", mpath)
    try:
        action = parse_action(entry.get("action", ""))
    except InputError as exc:
        raise InputError(f"{where} ({cid}): {exc}", mpath) from exc
    trajectory = entry.get("trajectory")
    if trajectory is not None and not isinstance(trajectory, dict):
        raise InputError(f"{where} ({cid}): trajectory must be an lfo.trajectory/1 object", mpath)
    return Clip(
        id=cid, folder=str(folder), file=str(PurePosixPath(file)), action=action,
        sentence=str(entry.get("sentence") or sentence_for(action)),
        layout=_opt(entry, "layout", int, where, mpath), agent=_opt(entry, "agent", str, where, mpath),
        model_version=_opt(entry, "model_version", str, where, mpath), view=_opt(entry, "view", str, where, mpath),
        frames=_opt(entry, "frames", int, where, mpath), progress=_opt(entry, "progress", float, where, mpath),
        evaluator=_opt(entry, "evaluator", float, where, mpath), trajectory=trajectory,
        diagnostic=_flag(entry, "diagnostic", where, mpath),
    )


def _flag(entry: dict, key: str, where: str, mpath: Path) -> bool:
    value = entry.get(key, False)
    if not isinstance(value, bool):
        raise InputError(f"{where}: {key} must be true or false, got {str(value)[:40]!r}", mpath)
    return value


def _safe_relative(file: str) -> bool:
    if not file or "\\" in file or "\x00" in file:
        return False
    p = PurePosixPath(file)
    return not p.is_absolute() and ".." not in p.parts and not file.startswith("~")


def _opt(entry: dict, key: str, kind: type, where: str, mpath: Path):
    value = entry.get(key)
    if value is None:
        return None
    try:
        if kind is int and (isinstance(value, bool) or float(value) != int(value)):
            raise ValueError
        return kind(value)
    except (TypeError, ValueError):
        raise InputError(f"{where}: {key} {value!r} is not a {kind.__name__}", mpath) from None
