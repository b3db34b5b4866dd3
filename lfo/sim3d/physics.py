"""Hand control: slide a cube along a planned straight path, in full physics.

A slide is what a person does: reach above the cube, lower the palm onto it, close the hand
(a weld to the palm), slide it on the table along the straight line to the target at the
performer's speed (the yaw turning with it, by the shortest equivalent angle mod pi/2), hold
still, let go and lift. The table resists with real friction; the other cube is a free body,
so if the moving cube or the hand hits it, the contact solver decides what happens to it.
The pose the moving cube actually reached is read back from the physics.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from lfo.core.angles import wrap_quarter
from lfo.core.constants import DEFAULT_SPEED, FPS
from lfo.core.demonstration import Demonstration, Step
from lfo.sim3d.scene import Scene

#: Palm origin above the cube top when gripping: palm half thickness 12 mm + 2 mm clearance.
GRIP_CLEARANCE = 0.014
#: Palm origin above the cube top while reaching over the table.
HOVER = 0.09

FrameCallback = Callable[[Scene], None]


@dataclass
class Segment:
    """The hand target moves linearly from ``start`` to ``end`` (x, y, z, yaw) in ``duration`` s."""

    start: np.ndarray
    end: np.ndarray
    duration: float
    ease: bool = True  # smooth start/stop (reaching); False = constant speed (sliding)


class Hand:
    """Drives the scene's hand; calls ``on_frame(scene)`` at ``fps`` of simulated time.

    Args:
        scene: the compiled scene.
        speed: sliding speed of the cube (m/s), the performers' speed.
        reach_speed: speed of the free hand moving between cubes (m/s).
        fps: frame rate of ``on_frame`` calls.
        on_frame: called once per frame of simulated time (e.g. to record poses or render).
    """

    def __init__(self, scene: Scene, speed: float = DEFAULT_SPEED, reach_speed: float = 1.2, fps: float = FPS,
                 on_frame: FrameCallback | None = None):
        self.scene = scene
        self.speed = float(speed)
        self.reach_speed = float(reach_speed)
        self.fps = float(fps)
        self.on_frame = on_frame
        self._dt = float(scene.model.opt.timestep)
        # The hand's commanded pose is updated at 100 Hz (5 physics steps): smooth enough for
        # the actuators, and it keeps Python out of the inner loop.
        self._substeps = max(1, int(round(0.01 / self._dt)))
        self._next_frame = float(scene.data.time)

    # -- low level -----------------------------------------------------------------------------
    def _run(self, seg: Segment, follow: Callable[[float], np.ndarray] | None = None) -> None:
        """Track one segment (or ``follow(s)`` for s in [0, 1]) step by step, recording frames."""
        n = max(1, int(round(seg.duration / (self._dt * self._substeps))))
        for i in range(1, n + 1):
            s = i / n
            if seg.ease:
                s = s * s * (3 - 2 * s)
            target = follow(s) if follow is not None else seg.start + s * (seg.end - seg.start)
            self.scene.set_hand_target(*target)
            if self.on_frame is None:
                self.scene.step(self._substeps)
            else:
                for _ in range(self._substeps):
                    self.scene.step()
                    self._maybe_record()

    def _hold(self, seconds: float) -> None:
        here = self._target()
        self._run(Segment(here, here, seconds))

    def _maybe_record(self) -> None:
        if self.on_frame is None:
            return
        while self.scene.data.time + 1e-9 >= self._next_frame:
            self.on_frame(self.scene)
            self._next_frame += 1.0 / self.fps

    def _target(self) -> np.ndarray:
        """The hand's current commanded pose (x, y, z, yaw) in the table frame."""
        ctrl = np.array([self.scene.data.ctrl[self.scene.model.actuator(j).id] for j in
                         ("hand_x", "hand_y", "hand_z", "hand_yaw")])
        return ctrl + np.array([*self.scene.hand_home, 0.0])

    def _move_to(self, target, speed: float | None = None, min_time: float = 0.12) -> None:
        start = self._target()
        target = np.asarray(target, float)
        dist = float(np.linalg.norm(target[:3] - start[:3])) + 0.05 * abs(float(target[3] - start[3]))
        self._run(Segment(start, target, max(min_time, dist / (speed or self.reach_speed))))

    def start_recording(self) -> None:
        """Record a frame now and then every 1/fps of simulated time."""
        self._next_frame = float(self.scene.data.time)
        self._maybe_record()

    # -- primitives ----------------------------------------------------------------------------
    def slide(self, b: int, to, settle: float = 0.15) -> np.ndarray:
        """Slide block ``b`` straight to ``to`` = (x, y, theta); return the poses reached (2, 3).

        Args:
            b: the block to move (0 or 1).
            to: target table-frame pose (theta is taken mod pi/2, shortest turn).
            settle: seconds to hold still at the target before letting go.
        """
        sc = self.scene
        top = sc.block_size
        a = sc.block_poses()[b]
        to = np.asarray(to, float)
        yaw0 = float(a[2])
        hover = top + HOVER
        grip_z = top + GRIP_CLEARANCE
        self._move_to([a[0], a[1], hover, yaw0])
        self._move_to([a[0], a[1], grip_z, yaw0], speed=0.5, min_time=0.15)
        self._hold(0.08)
        sc.grip(b)
        # The palm's offset in the cube's frame at the moment of gripping keeps the slide exact
        # even if the palm closed a little off the cube's centre.
        cube = sc.block_pos(b)
        hand = sc.hand_pose()
        c, s_ = math.cos(yaw0), math.sin(yaw0)
        off = np.array([c * (hand[0] - cube[0]) + s_ * (hand[1] - cube[1]),
                        -s_ * (hand[0] - cube[0]) + c * (hand[1] - cube[1])])
        dyaw = float(hand[3] - yaw0)
        grip_z = float(hand[2])  # hold the height the palm closed at: pressing would add friction
        turn = float(wrap_quarter(to[2] - yaw0))
        dist = float(np.hypot(to[0] - a[0], to[1] - a[1]))
        duration = max(1.0 / self.fps, dist / self.speed)

        def follow(s: float) -> np.ndarray:
            yaw = yaw0 + s * turn
            cx, cy = a[0] + s * (to[0] - a[0]), a[1] + s * (to[1] - a[1])
            cs, sn = math.cos(yaw), math.sin(yaw)
            return np.array([cx + cs * off[0] - sn * off[1], cy + sn * off[0] + cs * off[1], grip_z, yaw + dyaw])

        start = self._target()
        self._run(Segment(start, follow(1.0), duration, ease=False), follow=follow)
        self._hold(settle)
        sc.release()
        here = self._target()
        self._move_to([here[0], here[1], hover, here[3]], speed=0.5, min_time=0.12)
        return sc.block_poses()

    def park(self) -> None:
        """Move the free hand back to its home pose above the performer's edge."""
        sc = self.scene
        here = self._target()
        self._move_to([here[0], here[1], max(here[2], sc.block_size + HOVER), here[3]])
        self._move_to([*sc.hand_home, 0.0])

    def wait(self, seconds: float) -> None:
        """Let the physics run with the hand held where it is."""
        self._hold(seconds)


def execute_plan(scene: Scene, start, steps, speed: float = DEFAULT_SPEED, fps: float = FPS,
                 on_frame: FrameCallback | None = None, park: bool = True) -> list[np.ndarray]:
    """Run a plan (``lfo.core.demonstration.Step`` list) in physics from ``start`` poses.

    Refused steps (``ok`` False) are skipped, as in the 2-D simulator.

    Returns:
        The poses (2, 3) reached after each step, in order (a refused step repeats the last).
    """
    scene.reset(start)
    hand = Hand(scene, speed=speed, fps=fps, on_frame=on_frame)
    hand.start_recording()
    reached, poses = [], scene.block_poses()
    for step in steps:
        if step.ok:
            poses = hand.slide(int(step.object), step.to)
        reached.append(poses.copy())
    if park:
        hand.park()
    return reached


def execute_demonstration(demo: Demonstration, scene: Scene | None = None, record_states: list | None = None
                          ) -> Demonstration:
    """Execute a performed (2-D) demonstration's plan in physics: the same plan, in 3-D.

    Every accepted step is slid by the hand in order; a refused one stays refused. The result
    has ``sim="3d"``, each step's ``to`` = the pose the moving cube reached, and ``frames`` =
    the poses the camera saw at ``demo.fps`` (reach, slide, release and the final park).

    Args:
        demo: the demonstration to execute (its ``start`` and ``steps``).
        scene: a scene to reuse (default: a new one on the demonstration's table).
        record_states: if given, a list that receives the full ``qpos`` of every frame (to render).
    """
    scene = scene or Scene.build(table=demo.table, block_size=demo.block_size)
    frames: list[np.ndarray] = []

    def on_frame(sc: Scene) -> None:
        frames.append(sc.block_poses())
        if record_states is not None:
            record_states.append(sc.data.qpos.copy())

    speed = demo.speed or DEFAULT_SPEED
    reached = execute_plan(scene, demo.start, demo.steps, speed=speed, fps=demo.fps, on_frame=on_frame)
    steps = [Step(s.object, tuple(float(v) for v in (r[s.object] if s.ok else s.to)), s.ok, s.progress)
             for s, r in zip(demo.steps, reached)]
    return replace(demo, steps=steps, frames=np.asarray(frames), sim="3d", extra=dict(demo.extra))
