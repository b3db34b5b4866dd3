"""A scripted performer: human-like demonstrations of the five actions, as true table poses.

Real performers do not move blocks in straight lines at constant speed. This module scripts
what the captures show: curved paths (cubic Bezier curves, a polar sweep for "around"), a
speed that rises and falls like a reaching hand (minimum-jerk sub-movements, some skewed,
some with a pause between them), a yaw that drifts as the hand turns the cube, a small
wobble when the hand lets go, and idle frames before and after each performance. A session
is ~20 performances one after another: each starts where the previous one ended or, when
that layout does not suit the next performance, after an unannotated reset in which the
performer re-arranges the blocks.

Everything here is true geometry in the table frame (metres, radians, full yaw, not wrapped
mod pi/2, because which glyph faces the camera depends on it); :mod:`lfo.synth.kinect`
turns it into what a camera would record.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from lfo.core.actions import parse_action
from lfo.core.constants import BLOCK_SIZE, FPS, TABLE_SIDE
from lfo.core.footprints import overlap

#: Geometry each action's performances satisfy, in block sizes (checked by the tests).
AROUND_MIN_SWEEP_DEG = 320.0  # the mover's bearing around the static block covers at least this
NEXT_TO_RANGE = (1.03, 1.28)  # final centre distance of "next to" (side by side: the evaluator wants <= 1.3)
CLEAR = math.sqrt(2.0) + 0.08  # a centre distance at which two squares cannot touch, any yaws

InView = Callable[[np.ndarray], np.ndarray]  # (N, 2) table xy -> (N,) bool: the camera sees it


@dataclass(frozen=True)
class Style:
    """How one performer performs: the parameters in which people differ.

    The defaults are the shared performer of ``../shared/data/ecat`` as :class:`Performer` has
    always scripted it (the default data set is unchanged by them); :data:`STYLES` are performers
    drawn far from it, for testing models on people they never saw.
    """

    speed: tuple[float, float] = (0.22, 0.4)  # mean hand speed of a slide, m/s (drawn per performance)
    flatness: tuple[float, float] = (1.6, 2.4)  # velocity bell (t(1-t))^q: 2 = minimum jerk, lower = a flat cruise
    pauses: float = 0.6  # chance of a pause between two sub-movements of a slide
    bend: float = 0.14  # path curvature: sideways control-point spread, fraction of the path's length
    start: float = 1.0  # start distances scaled (how far apart a performance begins)
    reach: float = 1.0  # end distances scaled: where closer stops, how far away goes, past's and around's offsets
    side: float = 0.5  # chance of passing on the left (past) / going counter-clockwise (around)
    overshoot: float = 0.0  # chance a slide overshoots its end by 10-25% and is brought back
    hide: float = 1.0  # how long the hand hides the cube: 1 = while sliding; 2 = twice as long before and after

    def to_json(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in self.__dict__.items()}


SHARED = Style()
#: Performers far from the shared one (each differs in two or three parameters).
STYLES: dict[str, Style] = {
    "short": Style(start=0.8, reach=0.6, speed=(0.18, 0.3)),  # small movements, stops early
    "long": Style(start=1.15, reach=1.6, speed=(0.35, 0.6)),  # big sweeping movements
    "fast": Style(speed=(0.5, 0.85), flatness=(1.1, 1.6), pauses=0.1),  # quick, even strokes
    "hesitant": Style(speed=(0.12, 0.22), pauses=1.0, overshoot=0.5),  # slow, stop-and-go, corrects overshoots
    "curvy": Style(bend=0.4, side=0.85, overshoot=0.2),  # wide arcs, always the same side
    "hidden": Style(hide=3.0, speed=(0.2, 0.32)),  # the hand covers the cube long before and after
}


@dataclass
class Performance:
    """One annotated performance inside a session (frames are session frames, inclusive).

    Attributes:
        action: canonical action name.
        moving: index of the block that moves (the sentence's subject).
        start, end: the annotated span (an annotator's, so a few frames off the motion).
        onset, stop: first and last frame of the hand's motion, release wobble excluded.
        release_end: last frame of the release wobble.
        clockwise: for "around", the direction of the sweep; None otherwise.
    """

    action: str
    moving: int
    start: int
    end: int
    onset: int
    stop: int
    release_end: int
    clockwise: bool | None = None

    def to_json(self) -> dict:
        d = {k: getattr(self, k) for k in ("action", "moving", "start", "end", "onset", "stop", "release_end")}
        if self.clockwise is not None:
            d["clockwise"] = self.clockwise
        return d


@dataclass
class ScriptedSession:
    """The true course of one session.

    Attributes:
        poses: (T, 2, 3) true table-frame poses (x, y, full yaw) per frame and block.
        hand: (T, 2) bool, a hand is on the block (it hides the top face, part of the sides).
        lifted: (T, 2) bool, the block is off the table in the performer's hands (unseen).
        performances: the annotated performances in order.
    """

    poses: np.ndarray
    hand: np.ndarray
    lifted: np.ndarray
    performances: list[Performance] = field(default_factory=list)


# ---------------------------------------------------------------------------------------------
# geometry helpers


def bezier(points: np.ndarray, n: int = 200) -> np.ndarray:
    """Dense samples (n, 2) of the Bezier curve with control ``points`` (k, 2) (de Casteljau)."""
    t = np.linspace(0.0, 1.0, n)[:, None, None]
    pts = np.repeat(np.asarray(points, float)[None], n, axis=0)
    while pts.shape[1] > 1:
        pts = (1 - t) * pts[:, :-1] + t * pts[:, 1:]
    return pts[:, 0]


def _unit(angle: float) -> np.ndarray:
    return np.array([math.cos(angle), math.sin(angle)])


def _bearing(v: np.ndarray) -> float:
    return math.atan2(v[1], v[0])


def min_jerk(tau: np.ndarray) -> np.ndarray:
    """The minimum-jerk position profile 10t^3 - 15t^4 + 6t^5 on [0, 1]."""
    tau = np.clip(tau, 0.0, 1.0)
    return tau**3 * (10 - 15 * tau + 6 * tau**2)


def bell(tau: np.ndarray, q: float) -> np.ndarray:
    """Position profile whose velocity is proportional to (t(1-t))^q: q = 2 is minimum jerk,
    smaller q a flatter cruise (a hand sweeping round a block), both smooth at rest."""
    if abs(q - 2.0) < 1e-9:
        return min_jerk(tau)
    grid = np.linspace(0.0, 1.0, 257)
    v = (grid * (1 - grid)) ** q
    cum = np.concatenate([[0.0], np.cumsum((v[1:] + v[:-1]) / 2)])
    return np.interp(np.clip(tau, 0, 1), grid, cum / cum[-1])


def speed_profile(rng: np.random.Generator, length: float, fps: float = FPS,
                  speed: tuple[float, float] = (0.22, 0.4), flatness: tuple[float, float] = (1.6, 2.4),
                  pauses: float = 0.6) -> np.ndarray:
    """Arc-length fraction (T,) from 0 to 1: one to three skewed bell-shaped sub-movements.

    The hand's mean speed is drawn from ``speed`` (m/s; the real spans last 40-100 frames and
    peak below 1 m/s); each sub-movement's velocity is a bell (t(1-t))^q with q drawn from
    ``flatness`` (2 = minimum jerk); between sub-movements the hand may pause for a few frames,
    as people do when they correct a slide.
    """
    k = int(rng.choice([1, 2, 3], p=[0.5, 0.35, 0.15]))
    cuts = np.sort(rng.uniform(0.25, 0.75, k - 1)) if k > 1 else np.array([])
    bounds = np.concatenate([[0.0], cuts, [1.0]])
    speed = rng.uniform(*speed)
    out = [np.zeros(1)]
    for i in range(k):
        frac = bounds[i + 1] - bounds[i]
        n = max(12, int(round(frac * length / speed * fps * rng.uniform(0.8, 1.25))))
        gamma = rng.uniform(0.85, 1.3)  # skew: early or late velocity peak
        tau = (np.arange(1, n + 1) / n) ** gamma
        out.append(bounds[i] + frac * bell(tau, rng.uniform(*flatness)))
        if i < k - 1 and rng.random() < pauses:
            out.append(np.full(int(rng.integers(2, 12)), bounds[i + 1]))
    s = np.concatenate(out)
    s[-1] = 1.0
    return s


def follow(path: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Positions (T, 2) at arc-length fractions ``s`` along the polyline ``path`` (K, 2)."""
    seg = np.hypot(*np.diff(path, axis=0).T)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    at = s * cum[-1]
    return np.stack([np.interp(at, cum, path[:, 0]), np.interp(at, cum, path[:, 1])], axis=-1)


def path_length(path: np.ndarray) -> float:
    return float(np.hypot(*np.diff(path, axis=0).T).sum())


# ---------------------------------------------------------------------------------------------
# the performer


@dataclass
class Performer:
    """Plans and times human-like performances on a square table.

    Args:
        rng: the one random generator (a session is reproducible from its seed).
        block_size: cube side (metres).
        table_side: table side (metres); the table frame is centred on it.
        in_view: optional predicate: can the camera see a block at these table points?
            Performers keep the blocks where the camera sees them.
        fps: frame rate.
        camera_xy: optional (2,) camera position on the table plane: performers mostly set a
            cube down with its two glyph sides (local +x and +y faces) towards the camera.
        style: how this performer performs (:class:`Style`; default the shared performer).
    """

    rng: np.random.Generator
    block_size: float = BLOCK_SIZE
    table_side: float = TABLE_SIDE
    in_view: InView | None = None
    fps: float = FPS
    camera_xy: np.ndarray | None = None
    style: Style = SHARED

    def set_down_yaw(self, xy: np.ndarray) -> float:
        """A yaw for a cube placed at ``xy``: glyph sides towards the camera, or (sometimes) any."""
        if self.camera_xy is None or self.rng.random() < 0.15:
            return float(self.rng.uniform(-math.pi, math.pi))
        to_camera = _bearing(np.asarray(self.camera_xy) - xy)
        return float(to_camera - math.pi / 4 + self.rng.normal(0, math.radians(22)))

    # -- checks ---------------------------------------------------------------------------------
    @property
    def reach(self) -> float:
        """Largest |x| or |y| of a block centre: the table edge minus most of a block."""
        return self.table_side / 2 - 0.75 * self.block_size

    def _ok_positions(self, xy: np.ndarray) -> bool:
        xy = np.atleast_2d(xy)
        if np.any(np.abs(xy) > self.reach):
            return False
        return bool(self.in_view is None or np.all(self.in_view(xy)))

    def _ok_motion(self, moving_poses: np.ndarray, static_pose: np.ndarray, gap: float = 0.002) -> bool:
        return self._ok_positions(moving_poses[:, :2]) and not np.any(
            overlap(moving_poses, static_pose, self.block_size, tol=-gap)
        )

    # -- layouts --------------------------------------------------------------------------------
    def start_distance(self, action: str) -> tuple[float, float]:
        """Range of start centre distances (block sizes) from which ``action`` is performed."""
        lo, hi = {"closer": (3.5, 6.5), "away": (1.55, 2.8), "next_to": (3.0, 6.0),
                  "past": (2.6, 5.0), "around": (1.6, 3.3)}[action]
        if self.style.start == 1.0:
            return lo, hi
        floor = {"closer": 2.2, "away": 1.5, "next_to": 2.0, "past": 2.0, "around": 1.6}[action]
        return max(floor, lo * self.style.start), max(floor + 0.3, hi * self.style.start)

    def sample_layout(self, action: str, moving: int, static: np.ndarray | None = None) -> np.ndarray:
        """A random non-overlapping layout (2, 3) from which ``action`` can start.

        ``static``: keep the static block at this pose (only the mover is placed), if possible.
        """
        b = self.block_size
        lo, hi = self.start_distance(action)
        keep = None if static is None else np.array(static, float)
        for attempt in range(500):
            if keep is not None and attempt < 40:
                static = keep
            else:
                static_xy = self.rng.uniform(-self.reach, self.reach, 2)
                static = np.array([*static_xy, self.set_down_yaw(static_xy)])
            if action == "around" and np.any(np.abs(static[:2]) > self.reach - 2.8 * b):
                continue
            d = self.rng.uniform(lo, hi) * b
            mover_xy = static[:2] + d * _unit(self.rng.uniform(-math.pi, math.pi))
            mover = np.array([*mover_xy, self.set_down_yaw(mover_xy)])
            if not self._ok_positions(np.stack([static[:2], mover_xy])):
                continue
            if overlap(mover, static, b, tol=-0.02):
                continue
            layout = np.empty((2, 3))
            layout[moving], layout[1 - moving] = mover, static
            return layout
        raise RuntimeError(f"no layout found for {action!r} on a {self.table_side} m table")  # pragma: no cover

    # -- planning -------------------------------------------------------------------------------
    def plan(self, action: str, mover: np.ndarray, static: np.ndarray) -> tuple[np.ndarray, float, bool | None] | None:
        """A path (K, 2), a total yaw turn and (for around) the direction, or None if unsuitable.

        Tries a few random variations; returns None when the layout does not suit ``action``
        (for example "closer" from a block that is already adjacent).
        """
        b = self.block_size
        d0 = float(np.hypot(*(mover[:2] - static[:2])))
        lo, hi = self.start_distance(action)
        if not (lo * b * 0.9 <= d0 <= hi * b * 1.15):
            return None
        planner = getattr(self, f"_plan_{action}")
        for _ in range(25):
            path, turn, cw = planner(mover, static, d0)
            if path is None:
                continue
            if self.camera_xy is not None and action != "next_to":
                # hands drift the cube's yaw back towards the set-up in which it is seen best
                facing = _bearing(np.asarray(self.camera_xy) - path[-1]) - math.pi / 4
                turn += 0.35 * ((facing - mover[2] - turn + math.pi) % (2 * math.pi) - math.pi)
            s = np.linspace(0, 1, 120)
            poses = np.column_stack([follow(path, s), mover[2] + turn * min_jerk(s)])  # as :meth:`motion` turns
            if self._ok_motion(poses, static, gap=0.005):  # room for the yaw wobble
                return path, turn, cw
        return None

    def _curve(self, a: np.ndarray, e: np.ndarray, bend: float | None = None, arrive: np.ndarray | None = None) -> np.ndarray:
        """A gently curved cubic Bezier from ``a`` to ``e``; ``arrive`` = final approach direction
        (``bend``: the style's unless given)."""
        bend = self.style.bend if bend is None else bend
        v = e - a
        length = float(np.hypot(*v))
        n = np.array([-v[1], v[0]]) / max(length, 1e-9)
        p1 = a + v / 3 + n * self.rng.normal(0, bend) * length
        if arrive is None:
            p2 = a + 2 * v / 3 + n * self.rng.normal(0, bend) * length
        else:
            p2 = e - arrive * self.rng.uniform(0.25, 0.45) * length
        return bezier(np.stack([a, p1, p2, e]))

    def _plan_closer(self, mover, static, d0):
        b, rng = self.block_size, self.rng
        beta = _bearing(mover[:2] - static[:2]) + rng.normal(0, math.radians(20))
        d1 = rng.uniform(max(1.55 * b, 0.25 * d0), max(1.6 * b, 0.6 * d0))
        if self.style.reach != 1.0:  # stops nearer (reach < 1) or further from the other cube
            d1 = float(np.clip(d1 * self.style.reach, 1.5 * b, 0.65 * d0))
        end = static[:2] + d1 * _unit(beta)
        return self._curve(mover[:2], end), rng.normal(0, math.radians(12)), None

    def _plan_away(self, mover, static, d0):
        b, rng = self.block_size, self.rng
        beta = _bearing(mover[:2] - static[:2]) + rng.normal(0, math.radians(25))
        gain = rng.uniform(max(2.0 * b, 0.6 * d0), 5.0 * b) * self.style.reach
        end = static[:2] + (d0 + gain) * _unit(beta)
        return self._curve(mover[:2], end), rng.normal(0, math.radians(12)), None

    def _plan_next_to(self, mover, static, d0):
        b, rng = self.block_size, self.rng
        to_mover = _bearing(mover[:2] - static[:2])
        # the static block's face that looks most towards the mover (sometimes the next one)
        k = round((to_mover - static[2]) / (math.pi / 2)) + (rng.choice([-1, 1]) if rng.random() < 0.25 else 0)
        normal = _unit(static[2] + k * math.pi / 2)
        lateral = np.array([-normal[1], normal[0]])
        dn = rng.uniform(1.06, 1.18) * b  # the real ones end 1.0-1.08 apart; 9 mm clear leaves room for the wobble
        t = rng.uniform(-0.25, 0.25) * b
        dist = math.hypot(dn, t)
        if dist > NEXT_TO_RANGE[1] * b * 0.98:
            t *= math.sqrt(max((NEXT_TO_RANGE[1] * b * 0.98) ** 2 - dn**2, 0)) / abs(t)
        end = static[:2] + dn * normal + t * lateral
        # people square the cube up with the one it stands next to
        square_up = (static[2] - mover[2] + math.pi / 4) % (math.pi / 2) - math.pi / 4
        turn = float(square_up) + rng.normal(0, math.radians(2.5))
        return self._curve(mover[:2], end, arrive=-normal), turn, None

    def _plan_past(self, mover, static, d0):
        b, rng = self.block_size, self.rng
        u = static[:2] - mover[:2]
        u = u / np.hypot(*u)
        side = rng.choice([-1.0, 1.0]) if self.style.side == 0.5 else (1.0 if rng.random() < self.style.side else -1.0)
        n = np.array([-u[1], u[0]]) * side
        h = rng.uniform(1.55, 2.4) * b * max(self.style.reach, 0.75)
        beyond = rng.uniform(1.6, 3.5) * b * self.style.reach
        via = static[:2] + n * h
        end = static[:2] + u * beyond + n * (h + rng.normal(0, 0.3 * b))
        ctrl = 2 * via - (mover[:2] + end) / 2  # a quadratic Bezier through ``via`` at t = 1/2
        return bezier(np.stack([mover[:2], ctrl, end])), rng.normal(0, math.radians(12)), None

    def _plan_around(self, mover, static, d0):
        b, rng = self.block_size, self.rng
        cw = bool(rng.random() < 1.0 - self.style.side)
        sweep = math.radians(rng.uniform(AROUND_MIN_SWEEP_DEG + 10, 390.0)) * (-1 if cw else 1)
        n = 240
        tau = np.linspace(0, 1, n)
        phi = _bearing(mover[:2] - static[:2]) + sweep * tau
        r_mid, r_end = (rng.uniform(1.65, 2.05) * b * max(self.style.reach, 0.85),
                        rng.uniform(1.65, 2.3) * b * max(self.style.reach, 0.85))
        radius = d0 + (r_mid - d0) * np.sin(np.pi * np.minimum(tau * 2, 1) / 2) ** 2
        radius += (r_end - r_mid) * np.clip(tau * 2 - 1, 0, 1) ** 2
        radius += rng.uniform(0, 0.18) * b * np.sin(2 * phi + rng.uniform(0, 2 * math.pi)) * np.sin(np.pi * tau)
        radius = np.maximum(radius, 1.58 * b)
        path = static[:2] + radius[:, None] * np.stack([np.cos(phi), np.sin(phi)], axis=-1)
        return path, rng.normal(0, math.radians(25)), cw

    # -- timing ---------------------------------------------------------------------------------
    def motion(self, mover: np.ndarray, path: np.ndarray, turn: float, speed: tuple[float, float] | None = None,
               flatness: tuple[float, float] | None = None, static: np.ndarray | None = None) -> tuple[np.ndarray, int]:
        """Frames (T, 3) of the hand sliding ``mover`` along ``path``, then the release wobble.

        ``speed`` and ``flatness`` default to the style's; ``static``: the other cube, which an
        overshoot must not run into. Returns the poses and the number of motion frames before
        the wobble starts.
        """
        rng, style = self.rng, self.style
        speed = style.speed if speed is None else speed
        flatness = style.flatness if flatness is None else flatness
        s = speed_profile(rng, path_length(path), self.fps, speed, flatness, style.pauses)
        xy = follow(path, s)
        if style.overshoot > 0 and rng.random() < style.overshoot:
            longer, s2 = self._overshoot(xy, s, path, rng.uniform(0.1, 0.25), float(np.mean(speed)))
            probe = np.column_stack([longer, np.full(len(longer), mover[2] + turn)])
            if static is None or self._ok_motion(probe, static, gap=0.005):
                xy, s = longer, s2
        drift = rng.uniform(0.5, 2.5) * math.radians(1) * np.sin(np.pi * s) * np.sin(
            2 * np.pi * rng.uniform(0.5, 1.5) * np.linspace(0, 1, len(s)) + rng.uniform(0, 2 * math.pi))
        yaw = mover[2] + turn * min_jerk(s) + drift
        moving = np.column_stack([xy, yaw])
        # release: a small decaying wobble of the cube as the fingers let go
        m = int(rng.integers(6, 15))
        t = np.arange(1, m + 1)
        decay = np.exp(-t / rng.uniform(2.0, 4.0)) * np.sin(2 * np.pi * t / rng.uniform(4.0, 7.0))
        amp_xy = rng.uniform(0.0015, 0.004) * _unit(rng.uniform(-math.pi, math.pi))
        amp_yaw = math.radians(rng.uniform(0.5, 2.0)) * rng.choice([-1, 1])
        wobble = np.repeat(moving[-1:], m, axis=0)
        wobble[:, :2] += decay[:, None] * amp_xy
        wobble[:, 2] += decay * amp_yaw
        wobble[-1] = moving[-1]
        return np.concatenate([moving, wobble]), len(moving)

    def _overshoot(self, xy: np.ndarray, s: np.ndarray, path: np.ndarray, frac: float,
                   speed: float) -> tuple[np.ndarray, np.ndarray]:
        """The slide carried ``frac`` of its length past its end along its last direction, then
        brought back (``s`` extended to match, holding 1 there)."""
        u = path[-1] - path[-2]
        u = u / max(float(np.hypot(*u)), 1e-9)
        extra = frac * path_length(path)
        n = max(6, int(round(extra / max(speed, 1e-3) * self.fps)))
        out = min_jerk(np.arange(1, n + 1) / n)
        back = min_jerk(np.arange(1, n + 1) / n)
        excursion = np.concatenate([out, 1.0 - back])[:, None] * extra * u
        return np.concatenate([xy, xy[-1] + excursion]), np.concatenate([s, np.ones(2 * n)])

    def can_reset(self, current: np.ndarray, target: np.ndarray) -> bool:
        """Whether one block can go to its new place while the other still stands at its old one."""
        b = self.block_size
        return not (overlap(target[0], current[1], b, tol=-0.01) and overlap(target[1], current[0], b, tol=-0.01))

    def reset_moves(self, current: np.ndarray, target: np.ndarray) -> tuple[list[np.ndarray], list[bool]]:
        """Unannotated re-arrangement: per block that moves, its frames (T, 2, 3) and lifted flag.

        Blocks are slid one after the other along curves that clear the other block; if no
        clear slide is found the performer lifts the block over (it is unseen meanwhile).
        """
        segments, lifted = [], []
        poses = current.copy()
        order = [0, 1] if self.rng.random() < 0.5 else [1, 0]
        if overlap(target[order[0]], current[order[1]], self.block_size, tol=-0.01):
            order = order[::-1]
        for i in order:
            if np.allclose(poses[i], target[i]):
                continue
            other = poses[1 - i]
            best = None
            for _ in range(12):
                path = self._curve(poses[i, :2], target[i, :2], bend=0.25)
                s = np.linspace(0, 1, 80)
                test = np.column_stack([follow(path, s), poses[i, 2] + (target[i, 2] - poses[i, 2]) * s])
                if not np.any(overlap(test, other, self.block_size, tol=-0.002)) and self._ok_positions(test[:, :2]):
                    best = path
                    break
            n = max(10, int(path_length(best if best is not None else np.stack([poses[i, :2], target[i, :2]]))
                            / self.rng.uniform(0.4, 0.65) * self.fps))
            s = min_jerk(np.arange(1, n + 1) / n)
            seg = np.repeat(poses[None], n, axis=0)
            if best is not None:
                seg[:, i, :2] = follow(best, s)
            else:
                seg[:, i, :2] = poses[i, :2] + s[:, None] * (target[i, :2] - poses[i, :2])
            seg[:, i, 2] = poses[i, 2] + s * (target[i, 2] - poses[i, 2])
            segments.append(seg)
            lifted.append(best is None)
            poses = seg[-1].copy()
        return segments, lifted


def perform_session(action: str, n: int, rng: np.random.Generator, block_size: float = BLOCK_SIZE,
                    table_side: float = TABLE_SIDE, in_view: InView | None = None, fps: float = FPS,
                    camera_xy: np.ndarray | None = None, style: Style = SHARED) -> ScriptedSession:
    """Script one session: ``n`` performances of ``action`` one after another.

    Args:
        action: one of :data:`lfo.core.actions.ACTIONS` (aliases accepted).
        n: number of performances (>= 1).
        rng: random generator; the session is a pure function of its state.
        block_size, table_side, fps: the set-up.
        in_view: optional camera visibility predicate for table points (see :class:`Performer`).
        camera_xy: optional camera position on the table plane (see :class:`Performer`).
        style: the performer's :class:`Style` (default: the shared performer).

    Returns:
        The true poses, hand/lift masks and the annotated performances.
    """
    action = parse_action(action)
    if n < 1:
        raise ValueError(f"n must be at least 1, got {n}")
    perf = Performer(rng, block_size, table_side, in_view, fps, camera_xy, style)
    frames: list[np.ndarray] = []
    hand: list[np.ndarray] = []
    lifted: list[np.ndarray] = []
    performances: list[Performance] = []
    moving = int(rng.integers(2))
    layout = perf.sample_layout(action, moving)

    def idle(count: int) -> None:
        frames.append(np.repeat(layout[None], count, axis=0))
        hand.append(np.zeros((count, 2), bool))
        lifted.append(np.zeros((count, 2), bool))

    for k in range(n):
        if k and rng.random() < 0.7:
            moving = 1 - moving  # performers mostly alternate which cube they move
        plan = None if (k and rng.random() < 0.25) else perf.plan(action, layout[moving], layout[1 - moving])
        if plan is None:  # reset: the performer re-arranges the blocks for the next performance
            for attempt in range(50):
                target = perf.sample_layout(action, moving, layout[1 - moving] if attempt < 10 else None)
                if k and not perf.can_reset(layout, target):
                    continue
                plan = perf.plan(action, target[moving], target[1 - moving])
                if plan is not None:
                    break
            if plan is None:  # pragma: no cover - the samplers make this practically impossible
                raise RuntimeError(f"could not plan {action!r}")
            if k:
                segs, lifts = perf.reset_moves(layout, target)
                for seg, lift in zip(segs, lifts):
                    mover_i = int(np.argmax(np.abs(seg[-1] - seg[0]).sum(axis=1)))
                    frames.append(seg)
                    h = np.zeros((len(seg), 2), bool)
                    h[:, mover_i] = True
                    hand.append(h)
                    lifted.append(h.copy() if lift else np.zeros_like(h))
                    layout = seg[-1].copy()
                    idle(int(rng.integers(5, 12)))
                idle(int(rng.integers(20, 32)))  # at rest well before the next span (margins)
            layout = target
        if k == 0:
            idle(int(rng.integers(20, 45)))
        path, turn, cw = plan
        t0 = sum(len(f) for f in frames)
        lead = int(rng.integers(4, 10))  # the hand reaches the cube a few frames before it moves
        if action == "around":  # a sweep at a steadier speed, as in the real sessions
            rate = float(np.mean(style.speed) / np.mean(SHARED.speed))  # 1 for the shared performer
            move, n_motion = perf.motion(layout[moving], path, turn, (0.38 * rate, 0.55 * rate), (0.6, 1.2),
                                         static=layout[1 - moving])
        else:
            move, n_motion = perf.motion(layout[moving], path, turn, static=layout[1 - moving])
        seg = np.repeat(layout[None], len(move), axis=0)
        seg[:, moving] = move
        frames.append(seg)
        h = np.zeros((len(move), 2), bool)
        h[:, moving] = True
        hand.append(h)
        lifted.append(np.zeros((len(move), 2), bool))
        if style.hide != 1.0:  # the hand arrives earlier (and, below, lets go later)
            lead = int(round(lead * style.hide))
        if lead and len(hand) >= 2:
            hand[-2][-min(lead, len(hand[-2])):, moving] = True
        onset, stop = t0, t0 + n_motion - 1
        release_end = t0 + len(move) - 1
        start = max(0, onset + int(rng.integers(-5, 4)))
        end = release_end + int(rng.integers(-4, 5))
        layout = seg[-1].copy()
        idle(int(rng.integers(20, 40)))
        if style.hide > 1.0:
            hand[-1][: int(round((style.hide - 1.0) * 12)), moving] = True
        performances.append(Performance(action, moving, start, end, onset, stop, release_end, cw))
    return ScriptedSession(np.concatenate(frames), np.concatenate(hand), np.concatenate(lifted), performances)


__all__ = ["STYLES", "SHARED", "Performance", "Performer", "ScriptedSession", "Style", "perform_session", "bezier",
           "min_jerk", "speed_profile"]
