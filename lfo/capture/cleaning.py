"""Cleaning per-frame block poses: reject flicker, fill unseen frames, optional light smoothing.

- **Flicker**: a frame whose position is farther from *both* its seen neighbours than a hand can
  slide a block in that time (``max_speed``, default 2 m/s = 6.7 cm a frame at 30 fps), while the
  neighbours agree with each other, is a misread: it is removed and then filled. The same test
  runs on the yaw (mod pi/2) with ``max_turn`` (default 15 degrees a frame).
- **Fill**: x, y linear in time between seen frames; yaw on the circle of period pi/2 (angles
  x 4, unwrapped, interpolated, divided back). A gap longer than ``max_gap`` (1 s) is filled as
  "rest where last seen, then slide at a typical speed to where it reappears". Before the first /
  after the last seen frame the nearest seen pose is held.
- **Round the other block** (:func:`clean_blocks`, ``reroute``): a gap during which the block
  went round the other block while hidden behind it is refilled along an arc, the long way
  (:mod:`lfo.capture.occlusion`).
- **Smooth** (``smooth`` = window in frames, 0 = off): a centred moving average, yaw averaged
  on the circle, edges handled by shrinking the window.
- **Clear of the other block** (:func:`clean_blocks`): last, an unseen frame whose footprint
  would overlap another block's is moved out to where they touch
  (:func:`lfo.capture.occlusion.clear_of`): a filled path never runs through the other cube.
  Which frames were seen is kept (:attr:`CleanResult.seen`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lfo.capture.occlusion import clear_of, reroute_gaps
from lfo.core.angles import wrap_quarter
from lfo.core.constants import BLOCK_SIZE, FPS


@dataclass(frozen=True)
class CleaningParams:
    """Thresholds for :func:`clean_poses`."""

    max_speed: float = 2.0  #: m/s a hand can slide a block; faster single-frame jumps are flicker
    max_turn: float = math.radians(15)  #: rad per frame a hand can turn a block
    smooth: int = 3  #: moving-average window (frames); 0 or 1 = no smoothing
    max_gap: int = 30  #: longest gap (frames) filled by a straight ramp; longer: rest, then slide
    gap_speed: float = 0.5  #: m/s of that slide: the performers' median sliding speed (real sessions)
    reroute: bool = True  #: refill gaps that went round the other block (:mod:`lfo.capture.occlusion`)
    clear: bool = True  #: move unseen frames out of the other blocks' footprints (:func:`lfo.capture.occlusion.clear_of`)
    block_size: float = BLOCK_SIZE  #: the cubes' side (m), for that footprint test
    fps: float = FPS


@dataclass
class CleanResult:
    """Dense poses and what was done to get them."""

    poses: np.ndarray  # (L, 3), finite wherever the block was seen at least once
    filled: int  # frames that had no pose and were interpolated or held
    flicker: int  # frames rejected as flicker (then filled)
    rerouted: int = 0  # gaps refilled round the other block
    seen: np.ndarray | None = None  # (L,) bool: a pose was observed (and kept) in this frame; the rest are filled
    cleared: int = 0  # filled frames moved out of another block's footprint


def reject_flicker(poses: np.ndarray, params: CleaningParams = CleaningParams()) -> tuple[np.ndarray, int]:
    """Set single-frame jumps (position or yaw) to NaN; return (poses, frames rejected)."""
    poses = poses.copy()
    seen = np.flatnonzero(np.isfinite(poses[:, 0]))
    if len(seen) < 3:
        return poses, 0
    p = poses[seen]
    dt_prev = (seen[1:-1] - seen[:-2]) / params.fps
    dt_next = (seen[2:] - seen[1:-1]) / params.fps
    step = params.max_speed
    d_prev = np.linalg.norm(p[1:-1, :2] - p[:-2, :2], axis=1)
    d_next = np.linalg.norm(p[1:-1, :2] - p[2:, :2], axis=1)
    d_skip = np.linalg.norm(p[2:, :2] - p[:-2, :2], axis=1)
    jump = (d_prev > step * dt_prev) & (d_next > step * dt_next) & (d_skip <= step * (dt_prev + dt_next))
    turn = params.max_turn * params.fps
    a_prev = np.abs(wrap_quarter(p[1:-1, 2] - p[:-2, 2]))
    a_next = np.abs(wrap_quarter(p[1:-1, 2] - p[2:, 2]))
    a_skip = np.abs(wrap_quarter(p[2:, 2] - p[:-2, 2]))
    spin = (a_prev > turn * dt_prev) & (a_next > turn * dt_next) & (a_skip <= turn * (dt_prev + dt_next))
    bad = seen[1:-1][jump | spin]
    poses[bad] = np.nan
    return poses, int(len(bad))


def fill_gaps(poses: np.ndarray, max_gap: int = 30, speed: float = 0.5,
              fps: float = FPS) -> tuple[np.ndarray, int]:
    """Fill NaN frames (yaw on the pi/2 circle); return (poses, frames filled).

    A gap of up to ``max_gap`` frames is interpolated linearly (an occlusion during a slide).
    In a longer gap the block is taken to rest where it was last seen, then to slide to where it
    reappears at ``speed``, arriving as it reappears: a block hidden for seconds is mostly
    standing (the object block, occluded by the hand or the other block), and a linear ramp
    over a long gap would drag it across the table while the demonstration still goes on.
    Before the first / after the last seen frame the nearest seen pose is held. A block never
    seen stays all-NaN (the caller decides what that means).
    """
    out = poses.copy()
    seen = np.isfinite(poses[:, 0])
    if seen.all() or not seen.any():
        return out, 0
    t = np.arange(len(poses), dtype=float)
    ts = np.flatnonzero(seen).astype(float)
    # Knots: the seen frames, plus for each long gap a "start moving" knot holding the last pose.
    knot_t, knot_p = [ts], [poses[seen]]
    gaps = np.flatnonzero(np.diff(ts) > max_gap + 1)
    for g in gaps:
        t0, t1 = ts[g], ts[g + 1]
        p0, p1 = poses[int(t0)], poses[int(t1)]
        travel = math.ceil(float(np.hypot(*(p1[:2] - p0[:2]))) / speed * fps)
        start = max(t0, t1 - max(travel, 1))
        if start > t0:
            knot_t.append(np.array([start]))
            knot_p.append(p0[None])
    kt = np.concatenate(knot_t)
    kp = np.concatenate(knot_p)
    order = np.argsort(kt, kind="stable")
    kt, kp = kt[order], kp[order]
    out[:, 0] = np.interp(t, kt, kp[:, 0])
    out[:, 1] = np.interp(t, kt, kp[:, 1])
    yaw4 = np.unwrap(4 * kp[:, 2])
    out[:, 2] = wrap_quarter(np.interp(t, kt, yaw4) / 4)
    return out, int((~seen).sum())


def smooth_poses(poses: np.ndarray, window: int) -> np.ndarray:
    """Centred moving average of x, y and of the yaw on the pi/2 circle (window in frames)."""
    if window is None or window <= 1 or len(poses) < 2:
        return poses
    half = int(window) // 2
    kernel = np.ones(2 * half + 1)
    count = np.convolve(np.ones(len(poses)), kernel, mode="same")
    out = poses.copy()
    for k in (0, 1):
        out[:, k] = np.convolve(poses[:, k], kernel, mode="same") / count
    z = np.exp(4j * poses[:, 2])
    zs = np.convolve(z, kernel, mode="same")
    out[:, 2] = wrap_quarter(np.angle(zs) / 4)
    return out


def clean_poses(poses: np.ndarray, params: CleaningParams = CleaningParams()) -> CleanResult:
    """Flicker rejection, gap filling and smoothing of one block's per-frame poses (L, 3)."""
    return clean_blocks({"block": poses}, params)["block"]


def clean_blocks(raw: dict[str, np.ndarray], params: CleaningParams = CleaningParams()) -> dict[str, CleanResult]:
    """:func:`clean_poses` for every block of a session, with gaps rerouted round the other blocks.

    Why per session: whether a gap went round another block depends on where that block was
    (:func:`lfo.capture.occlusion.reroute_gaps`); the other blocks' filled, unsmoothed poses are used.
    """
    stages = {}
    for name, poses in raw.items():
        unflickered, flicker = reject_flicker(poses, params)
        filled, n_filled = fill_gaps(unflickered, params.max_gap, params.gap_speed, params.fps)
        stages[name] = (np.isfinite(unflickered[:, 0]), filled, n_filled, flicker)
    out = {}
    for name, (seen, filled, n_filled, flicker) in stages.items():
        rerouted = 0
        if params.reroute and np.isfinite(filled[:, 0]).all():
            for other, (_, other_filled, _, _) in stages.items():
                if other != name:
                    filled, n = reroute_gaps(filled, seen, other_filled, params.fps, params.max_speed)
                    rerouted += n
        if np.isfinite(filled[:, 0]).all():
            filled = smooth_poses(filled, params.smooth)
        out[name] = CleanResult(filled, n_filled, flicker, rerouted, seen)
    if params.clear:  # after smoothing, so the final path is the one kept clear
        for name, res in out.items():
            for other, other_res in out.items():
                if other != name:
                    res.poses, n = clear_of(res.poses, res.seen, other_res.poses, params.block_size)
                    res.cleared += n
    return out
