"""The policies' view of a slide: observation and moves in the static cube's own frame.

Why a frame of its own: in the table frame (``lfo/Slide2D-v1``'s observation and continuous
action) the same action -- "go round B" -- is a different function for every place and turn of B
on the table, and a policy trained on a few thousand layouts does not learn it. Seen from B
(origin at its centre, axes along its faces), the move that performs an action barely depends on
where B stands; only the table's edges do, and they are in the observation.

Lengths are in units of ``REACH`` block sizes (the farthest a continuous move reaches from B).

## Observation (``OBS_DIM`` = 19, float32)

| index | observation |
|---|---|
| 0-1 | the moving cube's centre in B's frame / reach |
| 2-3 | relative yaw: cos 4Δθ, sin 4Δθ (a square repeats every 90°) |
| 4 | centre distance / reach |
| 5-6 | the moving cube's start centre in B's frame / reach |
| 7-10 | room from B's centre to the table edge along B's +x, +y, -x, -y / reach (at most 1.5) |
| 11-14 | the same from the moving cube's centre |
| 15 | moves made / the episode's moves |
| 16 | current progress (0..1) |
| 17 | bearing of the mover seen from B, swept since the start, / 2π (signed; counter-clockwise > 0) |
| 18 | 1 if the last move was refused (the scene is as it was), else 0 |

## Moves

Both heads name the target in polar terms around B, counted from where the mover is now, so
that going on round B is one constant move, and coming up to it or leaving it another.

Continuous, ``Box(-1, 1, (3,))``: bearing seen from B turned by ``a0 * π`` from the mover's
present bearing, centre distance ``1 + (a1 + 1) / 2 * (reach - 1)`` block sizes, yaw ``B's yaw +
a2 * π/4``. Discrete, ``Discrete(160)``: the cells of :class:`lfo.sim2d.grid.QualitativeGrid` (8
sectors x 5 gap rings x 4 yaw bins, the search agents' move set), with the sector counted from
the one nearest the mover's present bearing (cell ``sector * 20 + ring * 4 + yaw bin``; the
grid's own numbering, that ``lfo/Slide2D-v1`` uses, starts at B's +x face). The discrete
policies mask the cells whose slide would leave the table (:func:`on_table_cells`, the envs'
``action_masks()``).

:class:`StaticFrame` puts this view on one ``lfo/Slide2D-v1`` or ``lfo/Slide3D-v1`` env;
:class:`lfo.envs.slide2d_vector.Slide2DVectorEnv` steps many at once with the same arrays.
"""

from __future__ import annotations

import math

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from lfo.core.angles import wrap_pi, wrap_quarter
from lfo.sim2d import geometry
from lfo.sim2d.grid import QualitativeGrid

OBS_DIM = 19
#: How far a continuous move reaches from B, in block sizes: "away" from 4 block sizes must end
#: beyond 5.7 (the evaluator's d1 >= d0 / 0.7), and the table is 10 block sizes across.
REACH = 7.0
#: The nearest a continuous move ends to B's centre, in block sizes (faces touching at 1).
MIN_RADIUS = 1.0
#: The most room to an edge the observation reports (in reaches): beyond it, an edge is far.
MAX_ROOM = 1.5


def _rot(yaw: np.ndarray) -> np.ndarray:
    """(N, 2, 2) rotations from B's frame to the table frame."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


def room(points: np.ndarray, yaw: np.ndarray, extent) -> np.ndarray:
    """(N, 4) distance from each point to the table's edge along B's +x, +y, -x, -y (m)."""
    x0, y0, x1, y1 = (float(v) for v in extent)
    dirs = np.stack([yaw, yaw + math.pi / 2, yaw + math.pi, yaw - math.pi / 2], 1)  # (N, 4)
    ux, uy = np.cos(dirs), np.sin(dirs)
    px, py = points[:, 0:1], points[:, 1:2]
    with np.errstate(divide="ignore", invalid="ignore"):
        tx = np.where(ux > 1e-9, (x1 - px) / ux, np.where(ux < -1e-9, (x0 - px) / ux, np.inf))
        ty = np.where(uy > 1e-9, (y1 - py) / uy, np.where(uy < -1e-9, (y0 - py) / uy, np.inf))
    return np.maximum(np.minimum(tx, ty), 0.0)


def observe(poses: np.ndarray, start: np.ndarray, progress: np.ndarray, moves: np.ndarray, max_moves: int,
            swept: np.ndarray, extent, block_size: float, refused=None) -> np.ndarray:
    """(N, OBS_DIM) observations of N scenes; ``poses``/``start`` (N, 2, 3) with the mover first."""
    poses, start = np.asarray(poses, float), np.asarray(start, float)
    mover, static = poses[:, 0], poses[:, 1]
    reach = REACH * block_size
    to_b = np.swapaxes(_rot(static[:, 2]), 1, 2)  # table -> B's frame

    def in_b(xy):
        return np.einsum("nij,nj->ni", to_b, xy - static[:, :2]) / reach

    dth = 4 * (mover[:, 2] - static[:, 2])
    obs = np.column_stack([
        in_b(mover[:, :2]), np.cos(dth), np.sin(dth),
        np.hypot(*(mover[:, :2] - static[:, :2]).T) / reach, in_b(start[:, 0, :2]),
        np.minimum(room(static[:, :2], static[:, 2], extent) / reach, MAX_ROOM),
        np.minimum(room(mover[:, :2], static[:, 2], extent) / reach, MAX_ROOM),
        np.asarray(moves, float) / max(int(max_moves), 1), np.asarray(progress, float),
        np.asarray(swept, float) / (2 * math.pi),
        np.zeros(len(poses)) if refused is None else np.asarray(refused, float),
    ])
    return np.clip(obs, -4.0, 4.0).astype(np.float32)


def bearing(poses: np.ndarray) -> np.ndarray:
    """(N,) bearing of the mover seen from B, table frame (mover first)."""
    d = poses[:, 0, :2] - poses[:, 1, :2]
    return np.arctan2(d[:, 1], d[:, 0])


def turned(before: np.ndarray, after: np.ndarray) -> np.ndarray:
    """Bearing swept by one straight move (it never passes through B, so less than half a turn)."""
    return wrap_pi(bearing(after) - bearing(before))


def _cur_bearing(poses: np.ndarray) -> np.ndarray:
    """(N,) the mover's bearing seen from B, in B's frame (mover first)."""
    return bearing(poses) - poses[:, 1, 2]


def _current_sector(poses: np.ndarray, grid: QualitativeGrid) -> np.ndarray:
    return np.round(_cur_bearing(poses) / (2 * math.pi / grid.sectors)).astype(int) % grid.sectors


def targets(actions, poses: np.ndarray, discrete: bool, block_size: float,
            grid: QualitativeGrid | None = None) -> np.ndarray:
    """(N, 3) table-frame target poses the moves ``actions`` ask for in scenes ``poses`` (N, 2, 3), mover first."""
    poses = np.asarray(poses, float)
    static = poses[:, 1]
    if discrete:
        grid = grid or QualitativeGrid(block_size=block_size)
        cells = np.asarray(actions).reshape(-1).astype(int)
        if np.any((cells < 0) | (cells >= len(grid))):
            raise ValueError(f"discrete move outside 0..{len(grid) - 1}: {cells.tolist()}")
        per_sector = len(grid) // grid.sectors
        sector = (cells // per_sector + _current_sector(poses, grid)) % grid.sectors
        absolute = sector * per_sector + cells % per_sector
        return grid.targets_of(static, absolute)
    a = np.clip(np.asarray(actions, float).reshape(len(poses), 3), -1.0, 1.0)
    theta = static[:, 2] + _cur_bearing(poses) + math.pi * a[:, 0]
    r = block_size * (MIN_RADIUS + (a[:, 1] + 1) / 2 * (REACH - MIN_RADIUS))
    xy = static[:, :2] + r[:, None] * np.column_stack([np.cos(theta), np.sin(theta)])
    return np.column_stack([xy, wrap_quarter(static[:, 2] + a[:, 2] * math.pi / 4)])


def on_table_cells(poses: np.ndarray, block_size: float, table, grid: QualitativeGrid | None = None) -> np.ndarray:
    """(N, cells) bool: which discrete moves keep the mover on the table all the way, in scenes
    ``poses`` (N, 2, 3), mover first. This is the discrete head's action mask (as MaskablePPO's).
    Without it, the grid ring that "away" needs was off the table in the mover's direction, and the
    policy settled on the ring short of it (docs/agents.md). A scene where no cell stays on the
    table (only a table smaller than the grid's reach allows one) gets every cell, so that the
    policy still has a move, which the simulator then refuses."""
    grid = grid or QualitativeGrid(block_size=block_size)
    poses = np.asarray(poses, float).reshape(-1, 2, 3)
    n, k = len(poses), len(grid)
    scenes = np.repeat(poses, k, axis=0)
    ends = targets(np.tile(np.arange(k), n), scenes, True, block_size, grid)
    ok = geometry.path_on_table(scenes[:, 0], ends, block_size, table).reshape(n, k)
    ok[~ok.any(1)] = True
    return ok


def action_of(target: np.ndarray, poses: np.ndarray, block_size: float) -> np.ndarray:
    """(N, 3) continuous moves that ask for ``target`` in scenes ``poses`` (inverse of :func:`targets`, clipped)."""
    target, poses = np.atleast_2d(np.asarray(target, float)), np.asarray(poses, float).reshape(-1, 2, 3)
    static = poses[:, 1]
    d = target[:, :2] - static[:, :2]
    turn = wrap_pi(np.arctan2(d[:, 1], d[:, 0]) - static[:, 2] - _cur_bearing(poses))
    r = np.hypot(d[:, 0], d[:, 1]) / block_size
    a1 = 2 * (r - MIN_RADIUS) / (REACH - MIN_RADIUS) - 1
    yaw = wrap_quarter(target[:, 2] - static[:, 2]) / (math.pi / 4)
    return np.clip(np.column_stack([turn / math.pi, a1, yaw]), -1.0, 1.0).astype(np.float32)


def cell_of(target: np.ndarray, poses: np.ndarray, block_size: float, grid: QualitativeGrid | None = None) -> int:
    """The move (grid cell, sectors counted from the mover's) nearest ``target``: position, then yaw
    at one block size per 45°."""
    grid = grid or QualitativeGrid(block_size=block_size)
    poses = np.asarray(poses, float).reshape(1, 2, 3)
    cells = grid.targets(poses[0, 1])
    d = np.hypot(*(cells[:, :2] - np.asarray(target, float)[:2]).T)
    dyaw = np.abs(wrap_quarter(cells[:, 2] - float(target[2]))) / (math.pi / 4) * block_size
    best = int(np.argmin(d + dyaw))
    per_sector = len(grid) // grid.sectors
    sector = (best // per_sector - int(_current_sector(poses, grid)[0])) % grid.sectors
    return int(sector * per_sector + best % per_sector)


def single_spaces(discrete: bool, block_size: float) -> tuple[spaces.Space, spaces.Space]:
    """(observation space, action space) of one env seen this way."""
    obs = spaces.Box(-4.0, 4.0, (OBS_DIM,), np.float32)
    act = spaces.Discrete(len(QualitativeGrid(block_size=block_size))) if discrete else \
        spaces.Box(-1.0, 1.0, (3,), np.float32)
    return obs, act


class StaticFrame(gym.Wrapper):
    """One ``lfo/Slide2D-v1`` or ``lfo/Slide3D-v1`` env seen from the static cube (module docstring).

    The wrapped env's own step rules (refusals, physics, progress read after the rest) are kept;
    only the observation and the meaning of a move change. It wraps the env itself (not a
    ``TimeLimit`` around it) and truncates after ``max_moves`` moves, the episode length its
    observation counts against.
    """

    def __init__(self, env: gym.Env, max_moves: int = 10):
        if env is not env.unwrapped or not hasattr(env, "step_to"):
            raise TypeError("StaticFrame wraps an lfo/Slide2D or lfo/Slide3D env itself (no wrappers between)")
        super().__init__(env)
        self.max_moves = int(max_moves)
        self.discrete = bool(env.discrete)
        self.observation_space, self.action_space = single_spaces(self.discrete, env.sim.block_size)
        self._swept = 0.0

    def _mover_first(self, poses: np.ndarray) -> np.ndarray:
        m = self.env.moving
        return np.asarray(poses, float)[[m, 1 - m]][None]

    def _observation(self) -> np.ndarray:
        env = self.env
        refused = bool(env.steps) and not env.steps[-1].ok
        return observe(self._mover_first(env.poses), self._mover_first(env.start), [env._progress],
                       [len(env.steps)], self.max_moves, [self._swept], env.sim.table.extent,
                       env.sim.block_size, [refused])[0]

    def reset(self, **kwargs):
        _, info = self.env.reset(**kwargs)
        self._swept = 0.0
        return self._observation(), info

    def target(self, action) -> np.ndarray:
        """The table-frame target pose ``action`` asks for now."""
        env = self.env
        return targets(np.asarray(action)[None] if self.discrete else action, self._mover_first(env.poses),
                       self.discrete, env.sim.block_size, env.grid)[0]

    def action_masks(self) -> np.ndarray:
        """(cells,) bool of the discrete moves that keep the mover on the table (:func:`on_table_cells`)."""
        env = self.env
        if not self.discrete:
            raise ValueError("action_masks: the continuous moves have no cells to mask")
        return on_table_cells(self._mover_first(env.poses), env.sim.block_size, env.sim.table.extent, env.grid)[0]

    def step(self, action):
        before = self._mover_first(self.env.poses)
        _, reward, terminated, truncated, info = self.env.step_to(self.target(action))
        self._swept += float(turned(before, self._mover_first(self.env.poses))[0])
        truncated = truncated or (not terminated and len(self.env.steps) >= self.max_moves)
        return self._observation(), reward, terminated, truncated, info


def make_static(max_moves: int = 10, **kwargs) -> StaticFrame:
    """``lfo/Slide2DStatic-v1``: ``StaticFrame(lfo/Slide2D-v1(**kwargs), max_moves)``."""
    from lfo.envs.slide2d_v1 import Slide2DEnv

    return StaticFrame(Slide2DEnv(**kwargs), max_moves)
