"""``lfo/Slide3D-v0``: the same task as ``lfo/Slide2D-v0``, performed in MuJoCo physics.

An actuated hand (``assets/mjcf/hand``) slides the moving cube along the straight path to the
target on the table, with real friction and contact (:class:`lfo.sim3d.physics.Hand`); the
other cube is a free body, so if the moving cube (or the hand) hits it, physics decides what
happens to it. The pose the physics reached is what the step records.

## Action space

Exactly ``lfo/Slide2D-v0``'s (the decoding is inherited from :class:`Slide2DEnv`): continuous
``Box(-1, 1, (3,))`` target pose of the moving block (x, y scaled to the table, yaw ``a * pi/4``),
or ``Discrete(160)`` cells of the qualitative grid around the static block (``discrete=True``).

## Observation space

``lfo/Slide2D-v0``'s ``Box(-2, 2, (16,))``, computed from the cube poses on the table plane as
the physics left them (x, y of each centre, yaw mod pi/2 from the cube's rotation).

## Reward

``reward = (progress_after - progress_before) - refused_penalty * refused``, progress scored on
the frames the camera sees during the move (30 fps of simulated time: reach, slide, release).
``info``: ``progress``, ``progress_gain``, ``refused_penalty``, ``ok``, ``frames``, ``reached``
(the moving cube's pose after the move), ``pushed`` (how far the static cube was moved, m).

A move is refused (recorded, not performed) only if its target is not wholly on the table: a
straight slide between two points on a rectangle stays on it. Unlike the 2-D simulator, a path
through the static block is not refused: the cubes collide. With ``refuse_contact=True`` it is
refused as the 2-D simulator refuses it (its swept corridor, from the poses physics left, meets
the other cube): an agent that will not push, as the policies act in physics.

## Episode end

Terminated when progress ``>= threshold`` or a cube left the table top (fell or tipped over,
``info["fallen"]``). Truncation after ``max_episode_steps`` (20 as registered) is ``TimeLimit``'s.

## Arguments

Those of ``lfo/Slide2D-v0`` (``action``, ``progress``, ``model_dir``, ``discrete``, ``layouts``,
``threshold``, ``refused_penalty``, ``speed``, ``table``, ``block_size``, ``settle``),
``render_mode`` ``"rgb_array"``: 640 x 480 frames from the Kinect's colour camera, and
``refuse_contact`` (default False, see Reward).

## Version history

- v0: first version (progress read at a move's last frame and at the start on one frame, as
  ``lfo/Slide2D-v0``).
- v1 (:mod:`lfo.envs.slide3d_v1`): progress read after 6 frames of rest, as ``lfo/Slide2D-v1``.
"""

from __future__ import annotations

import numpy as np

from lfo.core.actions import sentence_for
from lfo.core.demonstration import Demonstration
from lfo.envs.slide2d_v0 import Slide2DEnv
from lfo.sim3d.physics import Hand
from lfo.sim3d.scene import Scene


class Slide3DEnv(Slide2DEnv):
    """See the module docstring (it is the spec)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 30}

    def __init__(self, *args, render_mode: str | None = None, refuse_contact: bool = False, **kwargs):
        super().__init__(*args, render_mode=render_mode, **kwargs)
        self.refuse_contact = bool(refuse_contact)
        self.scene = Scene.build(table=self.sim.table.extent, block_size=self.sim.block_size)
        self.hand: Hand | None = None
        self._frames: list[np.ndarray] = []
        self._renderer = None

    def _record(self, scene: Scene) -> None:
        self._frames.append(scene.block_poses())

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        obs, info = super().reset(seed=seed, options=options)
        self.scene.reset(self.poses)
        self.poses = self.scene.block_poses()
        self._frames = []
        self.hand = Hand(self.scene, speed=self.sim.speed, fps=self.sim.fps, on_frame=self._record)
        self.hand.start_recording()
        return self._obs(), info

    def step(self, action):
        return self.step_to(self.target_of(action))

    def step_to(self, target) -> tuple:
        """:meth:`step` with the target pose given directly (table frame), as in ``lfo/Slide2D``."""
        if self._state is None or self.hand is None:
            raise RuntimeError("call reset() before step()")
        target = np.asarray(target, float).reshape(3)
        before = self._progress
        ok = bool(self.sim.table.contains(np.asarray(target, float)[None])[0])
        if ok and self.refuse_contact:  # the 2-D simulator's rule, on the poses physics left
            ok = self.sim.legal(self.poses, self.moving, target)
        frames, reached, pushed = 0, self.poses[self.moving].copy(), 0.0
        if ok:
            first = len(self._frames)
            static_before = self.poses[1 - self.moving].copy()
            self.poses = self.hand.slide(self.moving, target)
            seg = np.asarray(self._frames[first:] or [self.poses])
            frames = len(seg)
            prog, state = self.progress_model.extend(self._state, seg[None])
            self._state = state
            self._progress = self._read(prog)
            reached = self.poses[self.moving].copy()
            pushed = float(np.hypot(*(self.poses[1 - self.moving, :2] - static_before[:2])))
        fallen = any(abs(self.scene.block_height(b) - self.sim.block_size / 2) > 0.02 for b in range(2))
        return self._outcome(before, ok, reached if ok else target, frames, ended=fallen,
                             reached=reached.tolist(), pushed=pushed, fallen=bool(fallen))

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        if self._renderer is None:
            from lfo.sim3d.render import Renderer

            self._renderer = Renderer(self.scene)
        return self._renderer.rgb()

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        super().close()

    def demonstration(self, planner: str | None = None, seconds: float | None = None) -> Demonstration:
        """The episode as a performed 3-D demonstration: steps with the poses physics reached
        and the dense frames the camera saw (the demonstration's truth)."""
        frames = np.asarray(self._frames) if self._frames else None
        return Demonstration(
            start=np.asarray(self.start, float), moving=int(self.moving), steps=list(self.steps),
            block_size=self.sim.block_size, table=tuple(self.sim.table.extent), fps=self.sim.fps,
            speed=self.sim.speed, sim="3d", action=self.task, sentence=sentence_for(self.task),
            planner=planner, seconds=seconds, frames=frames,
        )
