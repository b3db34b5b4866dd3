"""Atomic file output: write a temporary file beside the target, then rename.

A run that fails half-way leaves no half-written file behind.
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
from pathlib import Path
from typing import Any, Iterator

from lfo.utils.errors import InputError


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str | None = None) -> Iterator[Path]:
    """Yield a temporary path in the target's folder; rename it onto ``path`` on success.

    The temporary file keeps the target's suffix (or ``suffix``) so that writers that
    pick a format by extension (imageio, matplotlib) still work.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp_path: Path | None = None
    try:  # created inside the try: a signal (SIGTERM is an exception in the commands) leaves no file
        fd, tmp = tempfile.mkstemp(
            prefix=f".{path.stem}.", suffix=suffix if suffix is not None else path.suffix, dir=path.parent
        )
        tmp_path = Path(tmp)
        os.close(fd)
        yield tmp_path
        os.chmod(tmp_path, 0o666 & ~_umask())  # mkstemp makes 0600; give the file normal permissions
        os.replace(tmp_path, path)
    except BaseException:
        if tmp_path is not None:
            tmp_path.unlink(missing_ok=True)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(path: str | os.PathLike, text: str) -> None:
    """Write ``text`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_bytes(path: str | os.PathLike, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically."""
    with atomic_path(path) as tmp:
        tmp.write_bytes(data)


def write_json(path: str | os.PathLike, obj: Any, indent: int | None = 1) -> None:
    """Write ``obj`` as JSON to ``path`` atomically (NaN/inf are refused: JSON has none)."""
    write_text(path, json.dumps(obj, indent=indent, allow_nan=False) + "\n")


def check_writable(path: str | os.PathLike, key: str = "out", folder: bool = False) -> Path:
    """Refuse, before any work starts, an output that could not be written; return it resolved.

    A command that fails only when it writes has done its work for nothing, or has written one
    output and not the next (``lfo.capture out=... plot=<read-only>``). Refused with an InputError
    naming ``key``: a folder where a file is wanted (or a file where a folder is), a path under a
    file, a folder this process cannot create files in (tried for real with a probe file that is
    removed at once: permission bits do not tell for root or a read-only mount). Nothing is created.
    """
    target = Path(path).expanduser().resolve()
    where = f"{key}={path}"
    if target.exists():
        if folder and not target.is_dir():
            raise InputError(f"{where}: is a file, expected a folder")
        if not folder and target.is_dir():
            raise InputError(f"{where}: is a folder, expected a file")
        probe = target if folder else target.parent
    else:
        probe = target.parent
        while not probe.exists():
            probe = probe.parent
        if not probe.is_dir():
            raise InputError(f"{where}: {probe} is a file, not a folder")
    try:
        fd, tmp = tempfile.mkstemp(prefix=".lfo-write-check.", dir=probe)
    except OSError as exc:
        raise InputError(f"{where}: cannot write in {probe} ({exc.strerror})") from None
    os.close(fd)
    os.unlink(tmp)
    return target
