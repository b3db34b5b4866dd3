"""The documented maxima of every input (docs/limits.md), kept in one place, and their checks.

A tiny file can ask for huge work: ``"fps": 1e7`` or ``"speed": 1e-9`` turn a one-step trajectory
into millions of interpolated frames, one marker at ``frame="30000000"`` makes a capture allocate
per-frame arrays for 30 M frames. Every loader checks its numbers against these bounds *before*
anything is allocated, so such an input is refused in milliseconds with one line naming the file
and the key (the command contract, ``../shared/docs/formats.md``). The bounds are generous:
orders of magnitude beyond the real captures (30 fps Kinect, sessions of minutes, slides of
0.1-1 m/s, a 1.5 m table, 0.15 m cubes), tight enough that the largest accepted input stays cheap.
"""

from __future__ import annotations

import math
from typing import Any

from lfo.utils.errors import InputError

#: Frame rate of a trajectory (``fps``), frames per second: the Kinect records 30.
MAX_FPS: float = 240.0
#: Sliding speed (``speed``, ``speed=``), m/s: performers slide 0.1-1 m/s.
MIN_SPEED: float = 1e-3
MAX_SPEED: float = 10.0
#: Frames of one take: a captured trajectory's ``frames``, or a performed one's steps after
#: interpolation (20 minutes at 30 fps; the real takes are a few seconds).
MAX_TAKE_FRAMES: int = 36_000
#: Steps of one performed trajectory (the agents make at most a few tens).
MAX_STEPS: int = 1_000
#: Trajectories in one file, and configurations (layouts) in one ``lfo.configs/1`` file or ``n=``.
MAX_TRAJECTORIES: int = 10_000
MAX_CONFIGS: int = 10_000
#: Frames of one captured session (2 hours at 30 fps): every frame number (markers, table,
#: annotation spans) and the session's ``length`` lie in ``[0, MAX_SESSION_FRAMES]``.
MAX_SESSION_FRAMES: int = 216_000
#: Side of a block (``block_size``), metres: the real cube is 0.1524.
MIN_BLOCK_SIZE: float = 0.01
MAX_BLOCK_SIZE: float = 1.0
#: Any coordinate (table extent, poses, camera-frame corners), metres from the origin.
MAX_COORD: float = 100.0
#: Size of a JSON input file (trajectories, configs, clip manifests), bytes.
MAX_JSON_BYTES: int = 64 * 2**20


def number(value: Any, where: str, lo: float, hi: float, integer: bool = False) -> float | int:
    """``value`` as a finite number (an int if ``integer``) in ``[lo, hi]``; else InputError naming ``where``.

    Strings and booleans are refused (``"moving": "one"``, ``"block_size": "big"``): JSON has numbers.
    """
    kind = "an integer" if integer else "a number"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{where}: expected {kind}, got {str(value)[:40]!r}")
    if integer and not float(value).is_integer():
        raise InputError(f"{where}: expected {kind}, got {value!r}")
    if not math.isfinite(value) or not lo <= value <= hi:
        raise InputError(f"{where}: {value!r} is outside [{lo:g}, {hi:g}] (docs/limits.md)")
    return int(value) if integer else float(value)


def table_extent(value: Any, where: str = "table") -> tuple[float, float, float, float]:
    """A table ``[xmin, ymin, xmax, ymax]`` of finite coordinates within MAX_COORD, min < max."""
    if not (isinstance(value, (list, tuple)) and len(value) == 4):
        raise InputError(f"{where}: expected [xmin, ymin, xmax, ymax], got {str(value)[:60]!r}")
    box = tuple(number(v, where, -MAX_COORD, MAX_COORD) for v in value)
    if not (box[0] < box[2] and box[1] < box[3]):
        raise InputError(f"{where}: expected [xmin, ymin, xmax, ymax] with min < max, got {list(value)!r}")
    return box  # type: ignore[return-value]


def file_size(path, limit: int = MAX_JSON_BYTES) -> None:
    """Refuse a file larger than ``limit`` bytes before it is read."""
    size = path.stat().st_size
    if size > limit:
        raise InputError(f"{size / 2**20:.0f} MiB is over the {limit / 2**20:.0f} MiB limit (docs/limits.md)", path)


def read_json(path) -> Any:
    """Parse a JSON input file; every way it can be bad is an InputError naming the file.

    Missing, a folder, over MAX_JSON_BYTES, not UTF-8, malformed, or nested so deep that the
    parser recurses out (``[`` x 100,000).
    """
    import json
    from pathlib import Path

    path = Path(path)
    if not path.is_file():
        raise InputError("no such file" if not path.exists() else "not a file", path)
    file_size(path)
    try:
        return json.loads(path.read_text(encoding="utf-8-sig"))
    except json.JSONDecodeError as exc:
        raise InputError(f"malformed JSON at line {exc.lineno} column {exc.colno}: {exc.msg}", path) from None
    except UnicodeDecodeError:
        raise InputError("not UTF-8 text", path) from None
    except RecursionError:
        raise InputError("malformed JSON: nested too deeply", path) from None
    except OSError as exc:
        raise InputError(f"cannot read: {exc.strerror}", path) from None
