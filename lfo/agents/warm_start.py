"""A policy's warm start: behavioural cloning from observation of the captured takes.

A capture records poses, not moves. Each take's annotated span is turned into the few straight
moves a policy would make: the mover's path is simplified (Douglas-Peucker, shapely's
``simplify``) with a tolerance raised until at most ``max_moves`` segments remain, and each
segment's end becomes a move -- in the static cube's frame, as the policy sees it
(:mod:`lfo.envs.static_frame`), from the observation at the segment's start (the scene then,
the progress the model gives the take so far, the moves made, the bearing swept).

The policy's mean (continuous head) is fitted to those moves by least squares, or its logits
(discrete head: the grid cell nearest each move's end) by cross-entropy with label smoothing;
the spread of the Gaussian and the critic are left to the policy gradient, so exploring is not
cloned away.
"""

from __future__ import annotations

import numpy as np
from shapely.geometry import LineString

from lfo.core.actions import parse_action
from lfo.envs import static_frame as frame
from lfo.models.datasets import demo_poses, span_frames

#: Douglas-Peucker tolerances tried, in block sizes, smallest first.
TOLERANCES = (0.25, 0.4, 0.6, 0.9, 1.3, 2.0, 3.0)


def path_corners(path_xy: np.ndarray, max_moves: int, block_size: float) -> list[int]:
    """Frame indices of the corners of the mover's path simplified to at most ``max_moves`` segments."""
    if len(path_xy) < 2:
        return [0]
    line = LineString(path_xy)
    for tol in TOLERANCES:
        kept = np.asarray(line.simplify(tol * block_size, preserve_topology=False).coords)
        if len(kept) - 1 <= max_moves:
            break
    idx, j = [], 0
    for p in kept:  # simplify keeps original vertices: find each, in order
        while j < len(path_xy) - 1 and not np.allclose(path_xy[j], p):
            j += 1
        idx.append(j)
    idx = sorted(set(idx))
    if len(idx) - 1 > max_moves:  # still too many at the coarsest tolerance: evenly spaced corners
        idx = [idx[round(k)] for k in np.linspace(0, len(idx) - 1, max_moves + 1)]
    return idx


def take_moves(demo, model, max_moves: int, block_size: float, extent, speed: float):
    """(observations (K, OBS_DIM), target poses (K, 3), scenes (K, 2, 3) mover first) of one take's moves."""
    poses = demo_poses(demo, speed)
    a, b = span_frames(demo, len(poses))
    span = np.asarray(poses[a:b + 1], float)[:, [demo.moving, 1 - demo.moving]]
    if len(span) < 2:
        return None
    corners = path_corners(span[:, 0, :2], max_moves, block_size)
    if len(corners) < 2:
        return None
    progress = np.asarray(model.score_poses(span[None], 0), float)[0]
    swept = np.concatenate([[0.0], np.cumsum(frame.turned(span[:-1], span[1:]))])
    at = np.asarray(corners[:-1])
    obs = frame.observe(span[at], np.repeat(span[:1], len(at), 0), progress[at], np.arange(len(at)), max_moves,
                        swept[at], extent, block_size)
    return obs, span[np.asarray(corners[1:]), 0], span[at]


def clone_takes(agent, demonstrations, model, sim) -> dict:
    """Fit ``agent``'s policy to the moves of the takes of ``model``'s action; return what was used."""
    import torch

    action = parse_action(model.action)
    obs, act = [], []
    takes = 0
    for d in demonstrations:
        if not d.action or parse_action(d.action) != action:
            continue
        got = take_moves(d, model, agent.max_moves, sim.block_size, sim.table.extent, sim.speed)
        if got is None:
            continue
        o, target, scenes = got
        if agent.discrete:
            act += [frame.cell_of(t, s, sim.block_size) for t, s in zip(target, scenes)]
        else:
            act += list(frame.action_of(target, scenes, sim.block_size))
        obs.append(o)
        takes += 1
    if not takes:
        return {"takes": 0, "moves": 0}
    o = torch.as_tensor(np.concatenate(obs))
    gen = torch.Generator().manual_seed(agent.seed)
    opt = torch.optim.Adam(agent.policy.parameters(), lr=3e-3)
    if agent.discrete:
        y = torch.as_tensor(np.asarray(act), dtype=torch.long)
        loss_fn = torch.nn.CrossEntropyLoss(label_smoothing=0.1)
    else:
        y = torch.as_tensor(np.clip(np.asarray(act), -0.97, 0.97), dtype=torch.float32)
    loss = torch.zeros(())
    for _ in range(agent.clone_steps):
        pick = torch.randint(len(o), (min(len(o), 256),), generator=gen)
        if agent.discrete:
            loss = loss_fn(agent.policy.logits(o[pick]), y[pick])
        else:
            loss = ((agent.policy.mode(o[pick]) - y[pick]) ** 2).sum(-1).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
    return {"takes": takes, "moves": len(o), "loss": round(float(loss.detach()), 4)}
