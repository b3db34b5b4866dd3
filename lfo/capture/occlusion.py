"""Unseen frames of a block that went round the other block while hidden behind it.

Why: the Kinect sees a cube only while one glyph face points at it, and a cube sliding round the
other one disappears behind it for a second or two (in the captured "around" session the mover
is seen in 4-62 % of each span's frames, gaps of up to 61 frames). :func:`lfo.capture.cleaning.fill_gaps`
joins the last and the next sighting the short way; for a block that was turning round the
other one *the other way* before it vanished and after it reappeared, the short way is wrong
and a 320 degree circle became a 40 degree arc (5 of 19 "around" demonstrations swept under
130 degrees that way).

:func:`reroute_gaps` refills such gaps along an arc round the other block: bearing (seen from
the other block) and distance interpolated from the last to the next sighting, the long way
round, at a constant rate over the whole gap (a block hidden while circling keeps moving).
A gap is rerouted only when the block's own motion just before and just after the gap turns
round the other block in the same sense, the opposite sense to the short way, each at
``min_rate`` or more, and the long way can be slid in the gap's time at a hand's speed
(``max_speed``; this keeps sensor noise over a 2-frame gap from becoming a circle). The
block's own velocity is used, not the relative one, so a still block is never moved round a
moving one. Gaps whose short way is already consistent are left as
:func:`~lfo.capture.cleaning.fill_gaps` filled them.
"""

from __future__ import annotations

import math

import numpy as np

from lfo.core.angles import wrap_pi
from lfo.core.constants import FPS
from lfo.core.footprints import separation
from lfo.core.frame_runs import runs

#: Frames on each side of a gap (of the filled track) that measure how the block was turning.
#: Filled frames count: the real "around" mover is seen in short runs (median 5 frames, a
#: quarter of them single frames), and windows of sightings alone missed 3 of the 5 gaps. Known limit: when two hidden stretches are fewer than this many frames
#: apart, the first one's short-way fill is in the second one's window and can veto it (a
#: test pins the case); it does not happen in the six real sessions.
CONTEXT = 8
#: Minimum turning rate (rad/s) about the other block, on both sides of the gap.
MIN_RATE = math.radians(10)


def turning_rate(xy: np.ndarray, centre: np.ndarray, fps: float = FPS) -> float:
    """Mean rate (rad/s) at which the points ``xy`` (n, 2), consecutive frames, turn round ``centre``."""
    if len(xy) < 2:
        return 0.0
    bearing = np.arctan2(xy[:, 1] - centre[1], xy[:, 0] - centre[0])
    return float(np.sum(wrap_pi(np.diff(bearing)))) * fps / (len(xy) - 1)


def reroute_gaps(poses: np.ndarray, seen: np.ndarray, other: np.ndarray, fps: float = FPS,
                 max_speed: float = 2.0, min_rate: float = MIN_RATE,
                 context: int = CONTEXT) -> tuple[np.ndarray, int]:
    """Refill the gaps of ``poses`` (L, 3, gaps already filled) that went round ``other`` (L, 3).

    ``seen`` (L,) marks the frames where the block was actually seen. Returns (poses, gaps
    rerouted); x, y change only inside rerouted gaps, the yaw is kept.
    """
    out = np.array(poses, dtype=float, copy=True)
    seen_idx = np.flatnonzero(seen)
    if len(seen_idx) < 2 or not np.isfinite(other[:, 0]).all():
        return out, 0
    rerouted = 0
    for g in np.flatnonzero(np.diff(seen_idx) > 1):
        t0, t1 = int(seen_idx[g]), int(seen_idx[g + 1])
        centre = np.median(other[t0 : t1 + 1, :2], axis=0)
        before = np.arange(max(0, t0 - context), t0 + 1)
        after = np.arange(t1, min(len(out), t1 + context + 1))
        # The block's own motion: the other block held at its gap position.
        rate_before = turning_rate(poses[before, :2], centre, fps)
        rate_after = turning_rate(poses[after, :2], centre, fps)
        r0, r1 = out[t0, :2] - centre, out[t1, :2] - centre
        a0, a1 = math.atan2(r0[1], r0[0]), math.atan2(r1[1], r1[0])
        short = float(wrap_pi(np.array(a1 - a0)))
        turning = np.sign(rate_before)
        if (turning == 0 or np.sign(rate_after) != turning or np.sign(short) == turning
                or min(abs(rate_before), abs(rate_after)) < min_rate):
            continue
        sweep = short + turning * 2 * math.pi  # the long way round, in the sense it was turning
        tau = (np.arange(t0, t1 + 1) - t0) / (t1 - t0)
        bearing = a0 + sweep * tau
        radius = np.hypot(*r0) + (np.hypot(*r1) - np.hypot(*r0)) * tau
        arc = np.stack([centre[0] + radius * np.cos(bearing), centre[1] + radius * np.sin(bearing)], axis=1)
        if np.linalg.norm(np.diff(arc, axis=0), axis=1).sum() > max_speed * (t1 - t0) / fps:
            continue
        out[t0 : t1 + 1, :2] = arc
        rerouted += 1
    return out, rerouted


def clearance_radius(bearing: np.ndarray, yaw: np.ndarray, other_yaw: np.ndarray, size: float) -> np.ndarray:
    """Least centre distance, along ``bearing`` (rad, from the other square's centre), at which a
    square of yaw ``yaw`` clears the other square (yaw ``other_yaw``): their footprints touch there.

    Closed form of :func:`lfo.core.footprints.separation` along a ray: the centre offset along each
    edge normal grows linearly with the distance, the half-extents do not.
    """
    ux, uy = np.cos(bearing), np.sin(bearing)
    k = np.zeros_like(ux)
    for t in (yaw, other_yaw):
        c, s = np.cos(t), np.sin(t)
        k = np.maximum(k, np.maximum(np.abs(ux * c + uy * s), np.abs(uy * c - ux * s)))
    rel = yaw - other_yaw
    return 0.5 * size * (1 + np.abs(np.cos(rel)) + np.abs(np.sin(rel))) / np.maximum(k, 1e-9)


def clear_of(poses: np.ndarray, seen: np.ndarray, other: np.ndarray, size: float,
             margin: float = 1e-4) -> tuple[np.ndarray, int]:
    """Filled frames of ``poses`` (L, 3) whose footprint would overlap ``other``'s (L, 3), moved out.

    Why: a straight fill between two sightings on either side of the other cube runs through
    it, which no hand can slide. Each run of such unseen frames is put on the other cube's
    outline instead: the bearing (from the other cube) turns at a constant rate from the run's
    first frame to its last, the short way (the side the straight fill passed on), each frame at
    the distance where the footprints just touch (plus ``margin`` metres). Seen frames
    (``seen``, (L,)) are never moved. Returns (poses, frames moved).
    """
    out = np.array(poses, dtype=float, copy=True)
    seen = np.asarray(seen, bool)
    if not np.isfinite(other[:, 0]).all() or not np.isfinite(out[:, 0]).all():
        return out, 0
    inside = ~seen & (separation(out, other, size) < 0)
    moved = 0
    for a, b in runs(inside):
        idx = np.arange(a, b + 1)
        rel = out[idx, :2] - other[idx, :2]
        bearing = np.arctan2(rel[:, 1], rel[:, 0])
        if len(idx) > 1:
            tau = np.linspace(0.0, 1.0, len(idx))
            bearing = bearing[0] + float(wrap_pi(np.array(bearing[-1] - bearing[0]))) * tau
        elif np.hypot(*rel[0]) < 1e-9:  # on the other's centre: leave towards the last sighting
            ref = np.flatnonzero(seen[:a])
            d = out[ref[-1], :2] - other[a, :2] if len(ref) else np.array([1.0, 0.0])
            bearing = np.array([math.atan2(d[1], d[0])])
        radius = clearance_radius(bearing, out[idx, 2], other[idx, 2], size) + margin
        out[idx, 0] = other[idx, 0] + radius * np.cos(bearing)
        out[idx, 1] = other[idx, 1] + radius * np.sin(bearing)
        moved += len(idx)
    return out, moved

