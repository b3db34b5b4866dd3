"""The one demonstration type (in-memory ``lfo.trajectory/1``) and its single loader/writer.

A demonstration is either *captured* (dense ``frames`` at ``fps``) or *performed* (``steps``
from a start pose; frames are the straight-line interpolation of the steps). Everything
downstream (features, models, agents, the review app) reads poses through
:meth:`Demonstration.poses`, so both kinds are scored the same way.

Poses are ``(x, y, theta)`` in the table frame (metres, radians CCW, theta meaningful mod pi/2).
Arrays of frames have shape ``(T, 2, 3)``: frame, block, (x, y, theta).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from lfo.core import limits
from lfo.core.actions import parse_action
from lfo.core.angles import wrap_quarter
from lfo.core.constants import BLOCK_SIZE, DEFAULT_SPEED, FPS, TABLE_EXTENT
from lfo.utils import atomic
from lfo.utils.errors import InputError

FORMAT = "lfo.trajectory/1"

_KNOWN_KEYS = {
    "format", "action", "sentence", "block_size", "table", "moving", "start", "steps", "planner",
    "sim", "seconds", "frames", "fps", "source", "names", "speed",
}


@dataclass
class Step:
    """One agent move: block ``object`` slides straight to pose ``to``; ``ok`` False = refused."""

    object: int
    to: tuple[float, float, float]
    ok: bool = True
    progress: float | None = None

    def to_json(self) -> dict:
        d = {"object": int(self.object), "to": [float(v) for v in self.to], "ok": bool(self.ok)}
        if self.progress is not None:
            d["progress"] = float(self.progress)
        return d


@dataclass
class Demonstration:
    """One demonstration (captured or performed); see ``../shared/docs/formats.md``."""

    start: np.ndarray  # (2, 3) start poses of both blocks
    action: str | None = None
    sentence: str | None = None
    block_size: float = BLOCK_SIZE
    table: tuple[float, float, float, float] = TABLE_EXTENT
    moving: int = 0
    steps: list[Step] = field(default_factory=list)
    frames: np.ndarray | None = None  # (T, 2, 3) dense poses, the truth where present
    fps: float = FPS
    planner: str | None = None
    sim: str | None = None
    seconds: float | None = None
    source: dict | None = None
    names: list[str] | None = None
    speed: float | None = None  # m/s used to interpolate steps (extension; default DEFAULT_SPEED)
    extra: dict = field(default_factory=dict)  # unknown keys, kept verbatim on write

    @property
    def static(self) -> int:
        """Index of the static block (the one the sentence's object names)."""
        return 1 - self.moving

    def poses(self, speed: float | None = None) -> np.ndarray:
        """Dense per-frame poses ``(T, 2, 3)``: ``frames`` if present, else interpolated steps."""
        if self.frames is not None and len(self.frames):
            return self.frames
        return interpolate_steps(self.start, self.steps, fps=self.fps, speed=self._speed(speed))

    def step_frame_ends(self, speed: float | None = None) -> list[int]:
        """Index in :meth:`poses` of the last frame of each step (for per-step progress)."""
        ends, t = [], 0
        for _, _, _, n in _slides(self.start, self.steps, self.fps, self._speed(speed)):
            t += n
            ends.append(t)
        return ends

    def _speed(self, speed: float | None) -> float:
        """The interpolation speed: the caller's, else this demonstration's, else the default."""
        return speed or self.speed or DEFAULT_SPEED

    def to_json(self) -> dict:
        """The ``lfo.trajectory/1`` object (plain JSON types)."""
        d: dict[str, Any] = {"format": FORMAT}
        if self.action is not None:
            d["action"] = self.action
        if self.sentence is not None:
            d["sentence"] = self.sentence
        d["block_size"] = float(self.block_size)
        d["table"] = [float(v) for v in self.table]
        d["moving"] = int(self.moving)
        d["start"] = np.asarray(self.start, float).round(6).tolist()
        d["steps"] = [s.to_json() for s in self.steps]
        for key in ("planner", "sim", "seconds", "speed", "source", "names"):
            value = getattr(self, key)
            if value is not None:
                d[key] = value
        if self.frames is not None:
            d["frames"] = np.asarray(self.frames, float).round(6).tolist()
            d["fps"] = float(self.fps)
        d.update(self.extra)
        return d

    @classmethod
    def from_json(cls, obj: Any, where: str = "trajectory") -> "Demonstration":
        """Parse and validate one ``lfo.trajectory/1`` object; raise InputError naming ``where``."""
        if not isinstance(obj, dict):
            raise InputError(f"{where}: expected a JSON object, got {type(obj).__name__}")
        fmt = obj.get("format", FORMAT)
        if fmt != FORMAT:
            raise InputError(f"{where}: format {fmt!r} is not {FORMAT!r}")
        action = obj.get("action")
        if action is not None:
            action = parse_action(action)
        start = _poses_array(obj.get("start"), (2, 3), f"{where}.start")
        fps = limits.number(obj.get("fps", FPS), f"{where}.fps", 1e-3, limits.MAX_FPS)
        speed = obj.get("speed")
        if speed is not None:
            speed = limits.number(speed, f"{where}.speed", limits.MIN_SPEED, limits.MAX_SPEED)
        frames = obj.get("frames")
        if frames is not None:
            if not isinstance(frames, list) or len(frames) == 0:
                raise InputError(f"{where}.frames: empty (a captured demonstration needs at least one frame)")
            if len(frames) > limits.MAX_TAKE_FRAMES:
                raise InputError(f"{where}.frames: {len(frames)} frames is over {limits.MAX_TAKE_FRAMES} (docs/limits.md)")
            frames = _poses_array(frames, (None, 2, 3), f"{where}.frames")
        raw_steps = obj.get("steps") or []
        if not isinstance(raw_steps, list) or len(raw_steps) > limits.MAX_STEPS:
            raise InputError(f"{where}.steps: expected a list of at most {limits.MAX_STEPS} steps")
        moving = limits.number(obj.get("moving", 0), f"{where}.moving", 0, 1, integer=True)
        steps = []
        for i, s in enumerate(raw_steps):
            if not isinstance(s, dict) or "to" not in s:
                raise InputError(f"{where}.steps[{i}]: expected {{'object', 'to', 'ok'}}")
            to = _poses_array(s["to"], (3,), f"{where}.steps[{i}].to")
            obj_i = limits.number(s.get("object", moving), f"{where}.steps[{i}].object", 0, 1, integer=True)
            steps.append(Step(obj_i, tuple(to.tolist()), bool(s.get("ok", True)), s.get("progress")))
        table = limits.table_extent(obj.get("table", list(TABLE_EXTENT)), f"{where}.table")
        block_size = limits.number(obj.get("block_size", BLOCK_SIZE), f"{where}.block_size",
                                   limits.MIN_BLOCK_SIZE, limits.MAX_BLOCK_SIZE)
        if steps and frames is None:  # the frames the steps interpolate to, counted before any is made
            take_frames(start, steps, fps, speed or DEFAULT_SPEED, where)
        return cls(
            start=start, action=action, sentence=obj.get("sentence"), block_size=block_size,
            table=table, moving=moving, steps=steps, frames=frames,
            fps=fps, planner=obj.get("planner"), sim=obj.get("sim"),
            seconds=obj.get("seconds"), source=obj.get("source"), names=obj.get("names"),
            speed=speed, extra={k: v for k, v in obj.items() if k not in _KNOWN_KEYS},
        )


def _poses_array(value: Any, shape: tuple, where: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{where}: expected numbers of shape {shape}, got {str(value)[:60]!r}") from None
    if arr.ndim != len(shape) or any(s is not None and s != d for s, d in zip(shape, arr.shape)):
        raise InputError(f"{where}: expected shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{where}: contains NaN or infinite values")
    if arr.size and np.abs(arr).max() > limits.MAX_COORD:
        raise InputError(f"{where}: a coordinate beyond {limits.MAX_COORD:g} m (docs/limits.md)")
    return arr


def _n_frames(a: np.ndarray, b: np.ndarray, fps: float, speed: float) -> int:
    """Frames a straight slide from pose ``a`` to ``b`` takes at ``speed`` m/s (at least one)."""
    dist = float(np.hypot(*(b[:2] - a[:2])))
    return max(1, int(math.ceil(dist / speed * fps)))


def _slides(start, steps: Iterable[Step], fps: float, speed: float):
    """Per step: (step, poses before it, the moving block's target, frames it adds: 0 if refused).

    The one walk over the steps that interpolation and step indexing share, so they agree.
    """
    poses = np.array(start, dtype=float)
    for step in steps:
        b = np.asarray(step.to, dtype=float)
        if not step.ok:
            yield step, poses.copy(), b, 0
            continue
        a = poses[step.object].copy()
        yield step, poses.copy(), b, _n_frames(a, b, fps, speed)
        poses[step.object, :2] = a[:2] + (b[:2] - a[:2])  # exactly the last interpolated frame
        poses[step.object, 2] = b[2]


def take_frames(start, steps: Iterable[Step], fps: float, speed: float, where: str = "trajectory") -> int:
    """The frames the steps interpolate to at ``fps`` and ``speed``, counted without making them;
    InputError if that is over ``limits.MAX_TAKE_FRAMES`` (a tiny file must not ask for huge work)."""
    total = 1
    for _, _, _, n in _slides(start, steps, fps, speed):
        total += n
        if total > limits.MAX_TAKE_FRAMES:
            raise InputError(f"{where}: the steps at {fps:g} fps and {speed:g} m/s make over "
                             f"{limits.MAX_TAKE_FRAMES} frames (docs/limits.md)")
    return total


def interpolate_steps(start, steps: Iterable[Step], fps: float = FPS, speed: float = DEFAULT_SPEED) -> np.ndarray:
    """Frames of a performed demonstration: each accepted step slides straight at ``speed``.

    The yaw turns with the slide by the shortest equivalent angle (mod pi/2). Refused steps
    (``ok`` False) add no frames. The first frame is the start pose. The frame count is checked
    against ``limits.MAX_TAKE_FRAMES`` first (a caller's own speed, e.g. a model's, too).
    """
    steps = list(steps)
    take_frames(start, steps, fps, speed)
    out = [np.array(start, dtype=float)]
    for step, poses, b, n in _slides(start, steps, fps, speed):
        if n == 0:
            continue
        a = poses[step.object]
        t = (np.arange(1, n + 1) / n)[:, None]
        dtheta = float(wrap_quarter(b[2] - a[2]))
        seg = np.repeat(poses[None], n, axis=0)
        seg[:, step.object, :2] = a[:2] + t * (b[:2] - a[:2])
        seg[:, step.object, 2] = a[2] + t[:, 0] * dtheta
        seg[-1, step.object, 2] = b[2]
        out.extend(seg)
    return np.asarray(out)


def load_trajectories(path: str | os.PathLike) -> list[Demonstration]:
    """Read a trajectories file (a JSON list, or one object) into Demonstrations.

    Raises InputError naming the file on a missing file, bad JSON or an invalid entry.
    """
    path = Path(path)
    data = limits.read_json(path)
    items = data if isinstance(data, list) else [data]
    if len(items) > limits.MAX_TRAJECTORIES:
        raise InputError(f"{len(items)} trajectories is over {limits.MAX_TRAJECTORIES} (docs/limits.md)", path)
    demos = []
    for i, item in enumerate(items):
        try:
            demos.append(Demonstration.from_json(item, where=f"[{i}]"))
        except InputError as exc:
            raise InputError(exc.message, path) from None
    return demos


def save_trajectories(path: str | os.PathLike, demos: Iterable[Demonstration]) -> None:
    """Write demonstrations as a JSON list of ``lfo.trajectory/1``, atomically."""
    atomic.write_json(path, [d.to_json() for d in demos], indent=None)
