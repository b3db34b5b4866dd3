"""The margin after a take: once the mover has come to rest, its next motion belongs to the next take.

A session is one person performing the action about 20 times in a row, so the frames kept after
an annotation span (the margin, 15 by default) often show the start of the next take: the mover
slides back to where the next performance begins. Read as part of this demonstration, that
motion undoes the action -- a "next to" that ends beside the other cube and then leaves it ends
1.3 block sizes away -- and the progress model was trained and measured on it (in 15 of the
110 real captures the mover leaves its end pose within the margin; 101 frames in all).

:func:`hold_next_take` keeps the end of the take and what belongs to it, and holds the scene
after it: from the span's end it follows the mover until it first comes to rest (slower than
``rest_speed``; a slide that runs on past the annotated end is kept, the annotations often end
a few frames early), and from the first frame at which the mover is then more than ``radius``
from that rest pose, having moved at ``rest_speed`` or faster again (a slow drift is not a new
take), every frame repeats the last one before it. The demonstration keeps its
length and its rest frames (the progress model reads a performance's result after it has come
to rest, as the agents' moves are read after :data:`lfo.envs.slide2d_v1.SETTLE` frames); the
frames held are counted in the session report and marked in ``source["held_from"]``.
"""

from __future__ import annotations

import numpy as np

#: Below this speed (block sizes per second) the mover is at rest (people slid at about 4).
REST_SPEED = 1.0
#: Farther than this (block sizes) from its rest pose, the mover has started the next take
#: (the cleaned tracks jitter by under 0.05 at rest).
LEAVE_RADIUS = 0.15


def next_take_start(frames: np.ndarray, moving: int, end: int, block_size: float, fps: float,
                    rest_speed: float = REST_SPEED, radius: float = LEAVE_RADIUS) -> int | None:
    """Index of the first frame after ``end`` that belongs to the next take, or None.

    Args:
        frames: ``(T, 2, 3)`` poses of the cut (span and margins).
        moving: index of the mover.
        end: index in ``frames`` of the span's last frame.
    """
    xy = np.asarray(frames, float)[:, moving, :2]
    if end >= len(xy) - 1:
        return None
    speed = np.r_[np.linalg.norm(np.diff(xy, axis=0), axis=1), 0.0] * (fps / block_size)
    slow = np.nonzero(speed[end:] < rest_speed)[0]
    if not len(slow):
        return None  # still moving at the end of the margin: nothing to tell apart
    rest = end + int(slow[0])
    far = np.linalg.norm(xy[rest:] - xy[rest], axis=1) > radius * block_size
    # the next take moves at slide speed again; a slow drift away from the rest pose is not one
    moved_fast = np.r_[False, np.maximum.accumulate(speed[rest:-1] >= rest_speed)]
    away = np.nonzero(far & moved_fast)[0]
    return rest + int(away[0]) if len(away) else None


def hold_next_take(frames: np.ndarray, moving: int, end: int, block_size: float, fps: float,
                   rest_speed: float = REST_SPEED, radius: float = LEAVE_RADIUS) -> tuple[np.ndarray, int | None]:
    """``frames`` with the next take's frames replaced by the last pose before it, and that
    frame's index (None when nothing was held; ``frames`` is then returned unchanged)."""
    k = next_take_start(frames, moving, end, block_size, fps, rest_speed, radius)
    if k is None:
        return frames, None
    held = np.array(frames, copy=True)
    held[k:] = held[k - 1]
    return held, k
