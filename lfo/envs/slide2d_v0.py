"""``lfo/Slide2D-v0``: slide block A to perform an action relative to block B, in the 2-D simulator.

Each step is one straight slide of the moving block to a target pose; the reward is the gain of
the progress function (learned :class:`lfo.models.progress.ProgressModel`, or the geometric
:class:`lfo.sim2d.rule_progress.RuleProgress`) over the frames a camera would see during the slide.

## Action space

Continuous (default), ``Box(-1, 1, (3,), float32)``: the target pose of the moving block.

| index | meaning | scaling |
|---|---|---|
| 0 | target x | ``xmin + (a + 1) / 2 * (xmax - xmin)`` (m, table frame) |
| 1 | target y | same with y |
| 2 | target yaw | ``a * pi / 4`` (rad; a square's yaw is defined mod pi/2) |

Discrete (``discrete=True``), ``Discrete(160)``: cell index of the
:class:`lfo.sim2d.grid.QualitativeGrid` around the static block, (8 sectors in B's frame) x
(5 gap rings 0.25, 0.75, 1.5, 3, 5 block sizes) x (4 yaw bins relative to B).

## Observation space

``Box(-2, 2, (16,), float32)``; positions divided by the table half-extent, relative offsets by
the table side, yaws as (cos 4θ, sin 4θ) because a square's yaw repeats every pi/2.

| index | observation |
|---|---|
| 0-3 | moving block A: x, y, cos 4θ, sin 4θ (relative to the table centre) |
| 4-7 | static block B: x, y, cos 4θ, sin 4θ |
| 8-9 | A's position in B's frame (x, y) |
| 10-11 | relative yaw cos 4Δθ, sin 4Δθ |
| 12 | centre distance A-B / table side |
| 13-14 | A's start position in B's frame (what "closer", "past" are measured from) |
| 15 | current progress (0..1) |

## Reward

``reward = (progress_after - progress_before) - refused_penalty * refused``. ``info`` carries
``progress``, ``progress_gain``, ``refused_penalty`` (the terms), ``ok`` and ``frames``.
A refused move (off the table, or its swept corridor hits B) is recorded and not performed.

## Episode end

Terminated when progress ``>= threshold``. Truncation after ``max_episode_steps`` moves
(20 as registered) is left to the ``TimeLimit`` wrapper, as Gymnasium does.

## Arguments

| argument | default | meaning |
|---|---|---|
| ``action`` | ``"around"`` | action to perform (``closer``, ``away``, ``next_to``, ``past``, ``around``) |
| ``progress`` | ``None`` | a progress model (begin/extend API); None = ``RuleProgress(action)`` |
| ``model_dir`` | ``None`` | a ProgressModel folder to load instead of ``progress`` |
| ``discrete`` | ``False`` | use the qualitative grid action space |
| ``layouts`` | ``None`` | an ``lfo.configs/1`` file path or ConfigSet; reset draws from it (or ``options["layout"]``) |
| ``threshold`` | ``0.95`` | progress that ends the episode |
| ``refused_penalty`` | ``0.02`` | reward subtracted for a refused move |
| ``speed`` | model's or ``DEFAULT_SPEED`` | sliding speed (m/s) for the frames |
| ``fps`` | ``FPS`` (30) | frame rate of the frames the progress model scores |
| ``table``, ``block_size`` | the real table and cube | geometry |
| ``render_mode`` | ``None`` | ``"rgb_array"`` for top-down frames |
| ``settle`` | ``0`` | frames of rest after the start and after each move before progress is read (``lfo/Slide2D-v1``: 6) |

## Version history

- v0: first version. Progress is read at a move's last frame, and at the start on one frame.
  A learned model's one-frame output is not a state it was trained on (0.24-0.33 on random
  layouts, against 0.00-0.02 after six frames of rest), so the first move's reward is off by that.
- v1 (:mod:`lfo.envs.slide2d_v1`): progress read after ``settle`` = 6 frames of rest, as the search
  agents read their moves.
"""

from __future__ import annotations

import math
import os

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from lfo.core.actions import parse_action, sentence_for
from lfo.core.angles import wrap_quarter
from lfo.core.constants import BLOCK_SIZE, FPS, TABLE_EXTENT
from lfo.core.demonstration import Demonstration, Step
from lfo.core.layouts import ConfigSet, Layout, load_configs
from lfo.sim2d import Sim2D, Table, random_layout
from lfo.sim2d.grid import QualitativeGrid
from lfo.sim2d.render import render_frame
from lfo.sim2d.rule_progress import RuleProgress

OBS_DIM = 16


class Slide2DEnv(gym.Env):
    """See the module docstring (it is the spec)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, action: str = "around", progress=None, model_dir: str | os.PathLike | None = None,
                 discrete: bool = False, layouts: str | os.PathLike | ConfigSet | None = None,
                 threshold: float = 0.95, refused_penalty: float = 0.02, speed: float | None = None,
                 table: tuple[float, float, float, float] = TABLE_EXTENT, block_size: float = BLOCK_SIZE,
                 render_mode: str | None = None, fps: float = FPS, settle: int = 0):
        if model_dir is not None:
            from lfo.models.progress import ProgressModel

            progress = ProgressModel.load(model_dir)
        self.progress_model = progress if progress is not None else RuleProgress(action, block_size)
        self.task = parse_action(getattr(self.progress_model, "action", action))
        if isinstance(layouts, (str, os.PathLike)):
            layouts = load_configs(layouts)
        if layouts is not None:
            table, block_size = layouts.table, layouts.block_size
        self.layouts = layouts
        self.sim = Sim2D(Table(tuple(table), float(block_size)),
                         speed=speed or getattr(self.progress_model, "speed", None), fps=fps)
        self.discrete = bool(discrete)
        self.grid = QualitativeGrid(block_size=float(block_size))
        self.threshold = float(threshold)
        self.refused_penalty = float(refused_penalty)
        self.settle = int(settle)
        if self.settle < 0:
            raise ValueError(f"settle={settle}: expected frames >= 0")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} is not one of {self.metadata['render_modes']}")
        self.render_mode = render_mode
        self.action_space = spaces.Discrete(len(self.grid)) if self.discrete else \
            spaces.Box(-1.0, 1.0, (3,), np.float32)
        self.observation_space = spaces.Box(-2.0, 2.0, (OBS_DIM,), np.float32)
        self.poses = np.zeros((2, 3))
        self.moving = 0
        self.start = np.zeros((2, 3))
        self.steps: list[Step] = []
        self._state = None
        self._progress = 0.0

    # ------------------------------------------------------------------ decoding
    def target_of(self, action) -> np.ndarray:
        """The target pose (table frame) an action means in the current state."""
        if self.discrete:
            return self.grid.target(self.poses[1 - self.moving], int(action))
        a = np.clip(np.asarray(action, dtype=float).reshape(3), -1.0, 1.0)
        t = self.sim.table.extent
        return np.array([t[0] + (a[0] + 1) / 2 * (t[2] - t[0]), t[1] + (a[1] + 1) / 2 * (t[3] - t[1]),
                         a[2] * math.pi / 4])

    def action_of(self, target: np.ndarray) -> np.ndarray:
        """The continuous action that asks for ``target`` (inverse of :meth:`target_of`)."""
        t = self.sim.table.extent
        return np.array([2 * (target[0] - t[0]) / (t[2] - t[0]) - 1, 2 * (target[1] - t[1]) / (t[3] - t[1]) - 1,
                         float(wrap_quarter(target[2])) / (math.pi / 4)], dtype=np.float32).clip(-1, 1)

    # ------------------------------------------------------------------ observation
    def _obs(self) -> np.ndarray:
        m, s = self.poses[self.moving], self.poses[1 - self.moving]
        half, centre = self.sim.table.half, self.sim.table.centre
        side = 2 * float(half.max())
        c, sn = math.cos(-s[2]), math.sin(-s[2])

        def in_b(p):
            d = p[:2] - s[:2]
            return np.array([c * d[0] - sn * d[1], sn * d[0] + c * d[1]]) / side

        dth = m[2] - s[2]
        obs = np.concatenate([
            (m[:2] - centre) / half, [math.cos(4 * m[2]), math.sin(4 * m[2])],
            (s[:2] - centre) / half, [math.cos(4 * s[2]), math.sin(4 * s[2])],
            in_b(m), [math.cos(4 * dth), math.sin(4 * dth)], [np.hypot(*(m[:2] - s[:2])) / side],
            in_b(self.start[self.moving]), [self._progress],
        ])
        return np.clip(obs, -2, 2).astype(np.float32)

    def _info(self, **kw) -> dict:
        return {"progress": float(self._progress), "moves": len(self.steps), **kw}

    # ------------------------------------------------------------------ API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start from ``options["layout"]`` (a Layout, or an index into ``layouts``), else a random
        layout drawn with the env's seeded generator (from ``layouts`` if given)."""
        super().reset(seed=seed)
        options = options or {}
        layout = options.get("layout")
        if isinstance(layout, (int, np.integer)):
            if self.layouts is None:
                raise ValueError("options['layout'] is an index but the env has no layouts file")
            layout = self.layouts.configs[int(layout)]
        if layout is None:
            if self.layouts is not None:
                layout = self.layouts.configs[int(self.np_random.integers(len(self.layouts.configs)))]
            else:
                layout = random_layout(self.np_random, self.sim.table)
        if not isinstance(layout, Layout):
            raise ValueError(f"options['layout'] must be a Layout or an index, got {type(layout).__name__}")
        self.poses = np.array(layout.blocks, float)
        self.start = self.poses.copy()
        self.moving = int(layout.moving)
        self.steps = []
        self._state = self.progress_model.begin(self.poses[None], self.moving)
        self._progress = self._read(self._state.progress)
        return self._obs(), self._info()

    def step(self, action):
        return self.step_to(self.target_of(action))

    def step_to(self, target) -> tuple:
        """:meth:`step` with the target pose given directly (table frame) instead of an action:
        what a wrapper that decodes actions its own way calls (:mod:`lfo.envs.static_frame`)."""
        if self._state is None:
            raise RuntimeError("call reset() before step()")
        target = np.asarray(target, float).reshape(3)
        before = self._progress
        ok = self.sim.legal(self.poses, self.moving, target)
        frames = 0
        if ok:
            segs, n = self.sim.move_frames(self.poses, self.moving, target[None])
            frames = int(n[0])
            prog, state = self.progress_model.extend(self._state, segs)
            self.poses = segs[0, -1].copy()
            self.poses[self.moving] = target
            self._state = state
            self._progress = self._read(prog)
        return self._outcome(before, bool(ok), target, frames)

    def _read(self, progress) -> float:
        """The progress the env reports now: ``progress`` (at the last frame scored), or with
        ``settle`` > 0 the value after that many frames of rest at the current poses, read from a
        copy of the state (the episode goes on from the move's own last frame)."""
        if self.settle <= 0:
            return float(np.asarray(progress).reshape(-1)[0])
        rest = np.repeat(np.asarray(self.poses, float)[None, None], self.settle, axis=1)
        return float(np.asarray(self.progress_model.extend(self._state, rest)[0]).reshape(-1)[0])

    def _outcome(self, before: float, ok: bool, to, frames: int, ended: bool = False, **info):
        """Record the step (``to`` = where the block went, or the refused target) and return
        Gymnasium's step tuple: reward = progress gain - refused penalty; terminated at the
        threshold (or when ``ended``)."""
        self.steps.append(Step(self.moving, tuple(float(v) for v in to), ok, float(self._progress) if ok else None))
        gain = self._progress - before
        penalty = 0.0 if ok else self.refused_penalty
        terminated = self._progress >= self.threshold or ended
        return self._obs(), float(gain - penalty), bool(terminated), False, self._info(
            ok=ok, progress_gain=float(gain), refused_penalty=float(-penalty), frames=frames, **info)

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        p = self._progress
        return render_frame(self.poses, self.sim.table.extent, self.sim.block_size, self.moving,
                            sentence_for(self.task), progress=p)

    def demonstration(self, planner: str | None = None, seconds: float | None = None) -> Demonstration:
        """The episode so far as a performed :class:`Demonstration` (refused moves kept)."""
        return self.sim.demonstration(self.start, self.moving, list(self.steps), action=self.task,
                                      sentence=sentence_for(self.task), planner=planner, seconds=seconds)
