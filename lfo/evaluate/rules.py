"""The project's own rule-based evaluator per action, and a geometric progress function.

:func:`evaluate` grades a demonstration 0, 0.5 or 1 from geometry alone, as the dissertation's
automatic evaluators did (but with rules written down, and the same for every agent).
Notation: ``d`` is the distance between the block centres, ``g`` the gap between the two
footprints (0 when touching), both in block sizes ``bs``; index 0 = first frame, 1 = last frame.
*Contact* means ``g <= 0.02 bs`` (3 mm) at some frame; *overlap* means the footprints
interpenetrate by more than 0.1 bs (less is tracking noise of two touching cubes).

- **closer**: 1 if ``d1 <= 0.7 d0`` and the blocks do not overlap at the end; 0.5 if ``d1 <= 0.9 d0``.
- **away**: 1 if ``d1 >= d0 / 0.7``; 0.5 if ``d1 >= d0 / 0.9``.
- **next_to**: only if not adjacent before (``g0 > 0.5 bs``): 1 if the mover ends *adjacent and
  aligned*: centres within 1.3 bs, the relative yaw within 20° (mod 90°) and no overlap at the
  end (the original system's evaluator: side by side, faces flush); 0.5 if ``g1 <= 1 bs`` (it
  came up to the other cube, but not beside it, or askew).
- **past**: on the motion line from the mover's start to its end, with ``u`` the static block's
  projection (0 = start, 1 = end): 1 if ``0 < u < 1``, the mover ends ``>= 1 bs`` beyond the
  projection, the static block is within 3 bs of the line (alongside, not far off) and there is
  no contact; 0.5 if ``u > 0``, the mover ends beyond it and the line passes within 5 bs.
- **around**: with the net signed bearing of the mover seen from the static block, summed frame
  by frame: 1 if it sweeps ``>= 300°`` without contact; 0.5 if ``>= 180°`` (or ``>= 300°`` with
  contact).

Everything else scores 0. For captured demonstrations the annotated span is graded (the frames
``source["span"]`` covers), not the margins around it.

:class:`RuleProgress` is a continuous progress in [0, 1] built from the same quantities, with
the incremental API of :class:`lfo.models.progress.ProgressModel` (``begin`` / ``extend`` /
``score_poses``): a real reward for agents, and the fallback where no learned model exists.
It reaches 1 a little beyond each rule's threshold, so progress >= 0.95 means the rule says 1.
(It is defined in :mod:`lfo.sim2d.rule_progress`, so environments can use it as their default.)
"""

from __future__ import annotations

import math

import numpy as np

from lfo.core import footprints
from lfo.core.actions import ACTIONS, parse_action
from lfo.core.angles import wrap_pi
from lfo.core.constants import BLOCK_SIZE
from lfo.core.demonstration import Demonstration
from lfo.features.qsr import relative_yaw
from lfo.sim2d.rule_progress import CONTACT, RuleProgress, RuleState

#: Block sizes of interpenetration still read as touching, not overlapping (tracking noise in captures).
OVERLAP_TOL = 0.1
#: "next to": the largest centre distance (block sizes) and relative yaw (degrees, mod 90) of an
#: ending beside the other cube (the original system's automatic evaluator).
ADJACENT = 1.3
ALIGNED_DEG = 20.0


def _span_poses(demo: Demonstration) -> np.ndarray:
    poses = demo.poses()
    src = demo.source or {}
    if demo.frames is not None and "span" in src and "frame0" in src:
        a = max(0, int(src["span"][0]) - int(src["frame0"]))
        b = min(len(poses), int(src["span"][1]) - int(src["frame0"]) + 1)
        if b - a >= 2:
            return poses[a:b]
    return poses


def measure(poses: np.ndarray, moving: int, block_size: float = BLOCK_SIZE) -> dict:
    """The quantities the rules read, from frames ``(T, 2, 3)`` (distances in block sizes)."""
    poses = np.asarray(poses, float)
    bs = block_size
    m, s = poses[:, moving], poses[:, 1 - moving]
    d = np.linalg.norm(m[:, :2] - s[:, :2], axis=1) / bs
    g = footprints.gap(m, s, bs) / bs
    bearing = np.arctan2(m[:, 1] - s[:, 1], m[:, 0] - s[:, 0])
    sweep = float(np.sum(wrap_pi(np.diff(bearing)))) if len(poses) > 1 else 0.0
    p0, p1 = m[0, :2], m[-1, :2]
    sc = np.median(s[:, :2], axis=0)
    line = p1 - p0
    length = float(np.hypot(*line))
    if length > 1e-9:
        u = float(np.dot(sc - p0, line) / length**2)
        lateral = float(abs(line[0] * (sc - p0)[1] - line[1] * (sc - p0)[0]) / length) / bs
        beyond = length * (1 - u) / bs
    else:
        u, lateral, beyond = 0.0, float(np.hypot(*(sc - p0))) / bs, 0.0
    return {
        "d0": float(d[0]), "d1": float(d[-1]), "g0": float(g[0]), "g1": float(g[-1]),
        "min_gap": float(g.min()), "contact": bool(g.min() <= CONTACT),
        "overlap_end": bool(footprints.overlap(m[-1], s[-1], bs, tol=OVERLAP_TOL * bs)),
        "sweep_deg": math.degrees(sweep), "u": u, "lateral": lateral, "beyond": beyond,
        "length": length / bs, "yaw1_deg": float(relative_yaw(m[-1, 2], s[-1, 2])),
    }


def grade(q: dict, action: str) -> float:
    """Score 0 / 0.5 / 1 from :func:`measure`'s quantities (the table in the module docstring)."""
    action = parse_action(action)
    if action == "closer":
        if q["d1"] <= 0.7 * q["d0"] and not q["overlap_end"]:
            return 1.0
        return 0.5 if q["d1"] <= 0.9 * q["d0"] else 0.0
    if action == "away":
        if q["d1"] >= q["d0"] / 0.7:
            return 1.0
        return 0.5 if q["d1"] >= q["d0"] / 0.9 else 0.0
    if action == "next_to":
        if q["g0"] <= 0.5:
            return 0.0
        if q["d1"] <= ADJACENT and q["yaw1_deg"] <= ALIGNED_DEG + 1e-9 and not q["overlap_end"]:
            return 1.0
        return 0.5 if q["g1"] <= 1.0 else 0.0
    if action == "past":
        if q["length"] < 1.0:
            return 0.0
        if 0 < q["u"] < 1 and q["beyond"] >= 1.0 and q["lateral"] <= 3.0 and not q["contact"]:
            return 1.0
        return 0.5 if q["u"] > 0 and q["beyond"] > 0 and q["lateral"] <= 5.0 else 0.0
    # around
    sweep = abs(q["sweep_deg"])
    if sweep >= 300 and not q["contact"]:
        return 1.0
    return 0.5 if sweep >= 180 else 0.0


def evaluate(demo: Demonstration, action: str) -> float:
    """Grade one demonstration for ``action``: 0, 0.5 or 1 (rules in the module docstring)."""
    return grade(measure(_span_poses(demo), demo.moving, demo.block_size), action)


__all__ = ["ACTIONS", "RuleProgress", "RuleState", "evaluate", "grade", "measure"]
