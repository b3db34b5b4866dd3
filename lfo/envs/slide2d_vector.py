"""Many ``lfo/Slide2D-v1`` episodes stepped at once, all their moves scored in one model call.

Each sub-env is ``StaticFrame(Slide2D-v1)`` (:mod:`lfo.envs.static_frame`): the same refusals,
the same reward (the progress gain read after :data:`~lfo.envs.slide2d_v1.SETTLE` frames of rest,
minus ``refused_penalty`` for a refused move), the same observation, truncation after
``max_moves`` moves. What differs is the cost: one step of N envs makes one batched ``extend``
call for the N moves (each to its own length) and one for their rests, where N single envs make
2N calls (64 envs: ~25 ms a step against ~450 ms). ``tests/envs/test_slide2d_vector.py`` checks
it step for step against N single wrapped envs.

The progress model's inputs are kept with the mover first (its features do not depend on the
blocks' order), so episodes that move block 0 and block 1 share one batch.

Autoreset: ``SAME_STEP`` (as :class:`gymnasium.vector.SyncVectorEnv` does it: the ended episode's
observation is in ``infos["final_obs"]``) or ``DISABLED`` (``autoreset=False``): an ended episode
stays as it ended, ignores further moves with reward 0, until ``reset(options={"reset_mask": m})``;
the training loops run lock-step episodes this way and read them back with :meth:`demonstration`.

Layouts: ``options["layouts"]`` (one per env being reset), else a ``layouts`` list or ConfigSet,
else :func:`lfo.sim2d.random_layout` with a curriculum knob: ``spread`` in [0, 1] keeps the
blocks ``3 - spread`` block sizes or more from the table's edges (2, the evaluation's layouts, at 1).
"""

from __future__ import annotations

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from lfo.core.actions import parse_action, sentence_for
from lfo.core.constants import BLOCK_SIZE, FPS, TABLE_EXTENT
from lfo.core.demonstration import Demonstration, Step
from lfo.core.layouts import ConfigSet, Layout
from lfo.envs import static_frame as frame
from lfo.envs.slide2d_v1 import SETTLE
from lfo.sim2d import Sim2D, Table, random_layout
from lfo.sim2d.grid import QualitativeGrid
from lfo.sim2d.rule_progress import RuleProgress


class Slide2DVectorEnv(VectorEnv):
    """See the module docstring (it is the spec)."""

    def __init__(self, num_envs: int = 16, action: str = "around", progress=None, discrete: bool = False,
                 max_moves: int = 10, threshold: float = 0.95, refused_penalty: float = 0.02,
                 speed: float | None = None, table=TABLE_EXTENT, block_size: float = BLOCK_SIZE, fps: float = FPS,
                 settle: int = SETTLE, layouts: ConfigSet | list | None = None, autoreset: bool = True,
                 spread: float = 1.0):
        if int(num_envs) < 1:
            raise ValueError(f"num_envs={num_envs}: expected at least 1")
        self.model = progress if progress is not None else RuleProgress(action, block_size)
        self.task = parse_action(getattr(self.model, "action", action))
        if isinstance(layouts, ConfigSet):
            table, block_size, layouts = layouts.table, layouts.block_size, list(layouts.configs)
        self.layouts = None if layouts is None else list(layouts)
        self.sim = Sim2D(Table(tuple(table), float(block_size)), speed=speed or getattr(self.model, "speed", None),
                         fps=fps)
        self.grid = QualitativeGrid(block_size=float(block_size))
        self.num_envs, self.discrete = int(num_envs), bool(discrete)
        self.max_moves, self.threshold = int(max_moves), float(threshold)
        self.refused_penalty, self.settle, self.spread = float(refused_penalty), int(settle), float(spread)
        self.metadata = {"autoreset_mode": AutoresetMode.SAME_STEP if autoreset else AutoresetMode.DISABLED}
        self.single_observation_space, self.single_action_space = frame.single_spaces(self.discrete, block_size)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        n = self.num_envs
        self.poses, self.start = np.zeros((n, 2, 3)), np.zeros((n, 2, 3))
        self.moving = np.zeros(n, int)  # which block of the layout moves (the arrays keep it first)
        self.progress, self.swept = np.zeros(n), np.zeros(n)
        self.moves, self.done, self.refused = np.zeros(n, int), np.zeros(n, bool), np.zeros(n, bool)
        self.steps: list[list[Step]] = [[] for _ in range(n)]
        self.state = None
        self._rng = np.random.default_rng()

    # ------------------------------------------------------------------ layouts
    def _draw(self) -> Layout:
        if self.layouts is not None:
            return self.layouts[int(self._rng.integers(len(self.layouts)))]
        edge = 3.0 - float(np.clip(self.spread, 0.0, 1.0))
        return random_layout(self._rng, self.sim.table, moving=int(self._rng.integers(2)), edge=edge)

    def _begin(self, idx: np.ndarray, layouts: list[Layout]) -> None:
        """Start the episodes ``idx`` at ``layouts`` (model state begun and read after the rest)."""
        blocks = np.array([np.asarray(lay.blocks, float)[[lay.moving, 1 - lay.moving]] for lay in layouts])
        self.poses[idx], self.start[idx] = blocks, blocks
        self.moving[idx] = [int(lay.moving) for lay in layouts]
        self.swept[idx], self.moves[idx], self.done[idx], self.refused[idx] = 0.0, 0, False, False
        for i in idx:
            self.steps[i] = []
        fresh = self.model.begin_many(blocks[:, None], 0)
        self.progress[idx] = self._rest(fresh, blocks)
        if self.state is None or len(idx) == self.num_envs and np.array_equal(idx, np.arange(self.num_envs)):
            self.state = fresh
        else:
            self._merge(idx, fresh)

    def _rest(self, state, poses: np.ndarray) -> np.ndarray:
        """Progress after ``settle`` frames of rest at ``poses`` (N, 2, 3), read from a copy of ``state``."""
        if self.settle <= 0:
            return np.asarray(state.progress, float).copy()
        rest = np.repeat(poses[:, None], self.settle, axis=1)
        return np.asarray(self.model.extend(state, rest)[0], float)

    def _merge(self, idx: np.ndarray, new) -> None:
        which = np.arange(self.num_envs)
        which[idx] = self.num_envs + np.arange(len(idx))
        self.state = type(self.state).gather([self.state, new], which)

    def _observe(self) -> np.ndarray:
        return frame.observe(self.poses, self.start, self.progress, self.moves, self.max_moves, self.swept,
                             self.sim.table.extent, self.sim.block_size, self.refused)

    # ------------------------------------------------------------------ API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start every episode (or those in ``options["reset_mask"]``); ``options["layouts"]``: their layouts."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        options = options or {}
        mask = np.ones(self.num_envs, bool) if options.get("reset_mask") is None else \
            np.asarray(options["reset_mask"], bool)
        idx = np.flatnonzero(mask)
        layouts = options.get("layouts")
        layouts = [self._draw() for _ in idx] if layouts is None else list(layouts)
        if len(layouts) != len(idx):
            raise ValueError(f"options['layouts']: {len(layouts)} layouts for {len(idx)} episodes")
        if len(idx):
            self._begin(idx, layouts)
        return self._observe(), {"progress": self.progress.copy()}

    def action_masks(self) -> np.ndarray:
        """(num_envs, cells) bool of the discrete moves that keep each mover on the table
        (:func:`lfo.envs.static_frame.on_table_cells`; MaskablePPO's method name). An ended
        episode, whose move is ignored, gets every cell (it is not computed)."""
        if not self.discrete:
            raise ValueError("action_masks: the continuous moves have no cells to mask")
        mask = np.ones((self.num_envs, len(self.grid)), bool)
        live = np.flatnonzero(~self.done)
        if len(live):
            mask[live] = frame.on_table_cells(self.poses[live], self.sim.block_size, self.sim.table.extent, self.grid)
        return mask

    def step(self, actions):
        active = ~self.done
        live = np.flatnonzero(active)
        targets = frame.targets(np.asarray(actions)[live], self.poses[live], self.discrete, self.sim.block_size,
                                self.grid)
        ok = self.sim.check_scenes(self.poses[live], 0, targets)
        before_poses, before = self.poses.copy(), self.progress.copy()
        frames = np.zeros(self.num_envs, int)
        moved = live[ok]
        if len(moved):
            batch, lengths = self.sim.scene_frames(self.poses[moved], 0, targets[ok])
            _, new = self.model.extend(type(self.state).gather([self.state], moved), batch, lengths=lengths)
            ends = batch[np.arange(len(moved)), lengths - 1].copy()
            ends[:, 0] = targets[ok]
            self.poses[moved] = ends
            self.progress[moved] = self._rest(new, ends)
            frames[moved] = lengths
            self._merge(moved, new)
        self.moves[live] += 1
        self.swept += frame.turned(before_poses, self.poses)
        for k, i in enumerate(live):
            self.steps[i].append(Step(int(self.moving[i]), tuple(float(v) for v in targets[k]), bool(ok[k]),
                                      float(self.progress[i]) if ok[k] else None))
        gain = self.progress - before  # 0 for the ended episodes, which did not move
        refused = np.zeros(self.num_envs, bool)
        refused[live[~ok]] = True
        self.refused[live] = refused[live]
        reward = gain - self.refused_penalty * refused
        terminated = active & (self.progress >= self.threshold)
        truncated = active & ~terminated & (self.moves >= self.max_moves)
        info = {"progress": self.progress.copy(), "progress_gain": gain, "ok": ~refused & active, "frames": frames}
        self.done |= terminated | truncated
        obs = self._observe()
        ended = terminated | truncated
        if self.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP and ended.any():
            info["final_obs"], info["_final_obs"] = obs.copy(), ended.copy()
            obs, _ = self.reset(options={"reset_mask": ended})
        return obs, reward.astype(np.float64), terminated, truncated, info

    def demonstration(self, i: int, planner: str | None = None, seconds: float | None = None) -> Demonstration:
        """Episode ``i`` so far as a performed :class:`Demonstration` (refused moves kept)."""
        m = int(self.moving[i])
        start = self.start[i][[0, 1]] if m == 0 else self.start[i][[1, 0]]
        return self.sim.demonstration(start, m, list(self.steps[i]), action=self.task,
                                      sentence=sentence_for(self.task), planner=planner, seconds=seconds)
