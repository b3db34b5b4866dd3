"""A small, generated clip set (``lfo.clips/1``) to try the review app, test it and benchmark it.

Top-down drawings of the two blocks (A red, moving; B blue, static) on the table, encoded as
H.264 MP4 with :func:`lfo.utils.video.write_mp4`. Each layout is performed for each action
by each model version (so A/B pairs exist), with made-up ``progress``/``evaluator`` scores.
Nothing here depends on a trained model or a renderer.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Sequence

import numpy as np

from lfo.core.actions import sentence_for
from lfo.core.clips import FORMAT
from lfo.core.constants import BLOCK_SIZE, FPS, TABLE_EXTENT
from lfo.core.demonstration import Demonstration, Step
from lfo.utils.atomic import write_json
from lfo.utils.video import write_mp4


def draw_frame(poses: np.ndarray, size: int = 96, table=TABLE_EXTENT, block_size: float = BLOCK_SIZE) -> np.ndarray:
    """One RGB frame (size x size) of both blocks seen from above."""
    import cv2

    img = np.full((size, size, 3), 236, np.uint8)
    xmin, ymin, xmax, ymax = table
    scale = size / max(xmax - xmin, ymax - ymin)
    half = block_size / 2
    corners = np.array([[-half, -half], [half, -half], [half, half], [-half, half]])
    for b, colour in ((1, (40, 90, 200)), (0, (210, 50, 40))):
        x, y, th = poses[b]
        rot = np.array([[math.cos(th), -math.sin(th)], [math.sin(th), math.cos(th)]])
        pts = corners @ rot.T + (x, y)
        px = np.stack([(pts[:, 0] - xmin) * scale, (ymax - pts[:, 1]) * scale], axis=1)
        cv2.fillPoly(img, [np.round(px).astype(np.int32)], colour, lineType=cv2.LINE_AA)
        cx, cy = px.mean(axis=0)
        cv2.putText(img, "AB"[b], (int(cx) - size // 30, int(cy) + size // 30), cv2.FONT_HERSHEY_SIMPLEX,
                    size / 300, (255, 255, 255), 1, cv2.LINE_AA)
    return img


def make_sample_clips(out_dir: str | os.PathLike, layouts: int = 2, actions: Sequence[str] = ("around", "closer"),
                      versions: Sequence[str] = ("v1", "v2"), frames: int = 20, size: int = 96,
                      agent: str = "greedy-continuous", seed: int = 0, reuse_video: bool = False) -> Path:
    """Write ``layouts x actions x versions`` clips and their ``manifest.json``; return the manifest.

    Args:
        out_dir: the folder (created).
        frames: frames per video (the demonstration is resampled to this many, keeping its duration).
        reuse_video: encode one video and copy it for every clip (fast, for load tests).
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(seed)
    clips, cache = [], {}
    for layout in range(layouts):
        start = np.array([[rng.uniform(-0.45, -0.15), rng.uniform(-0.4, 0.4), 0.0],
                          [rng.uniform(0.1, 0.4), rng.uniform(-0.3, 0.3), rng.uniform(-0.7, 0.7)]])
        for action in actions:
            for v, version in enumerate(versions):
                # three moves on a ring around B (never onto it): around turns, the others wander
                a0 = math.atan2(start[0, 1] - start[1, 1], start[0, 0] - start[1, 0])
                turn = 1.1 if action == "around" else 0.4
                steps = []
                for k in range(3):
                    ang = a0 + (k + 1) * turn * rng.uniform(0.6, 1.2)
                    r = rng.uniform(0.22, 0.4)
                    steps.append(Step(0, (float(start[1, 0] + r * math.cos(ang)), float(start[1, 1] + r * math.sin(ang)),
                                          float(rng.uniform(-0.7, 0.7))), True, float(0.3 + 0.2 * k + 0.1 * v)))
                demo = Demonstration(start=start, action=action, sentence=sentence_for(action), moving=0,
                                     steps=steps, planner=agent, sim="2d", speed=0.5)
                poses = demo.poses()
                idx = np.linspace(0, len(poses) - 1, frames).round().astype(int)
                fps = frames / max(len(poses) / FPS, 1e-3)
                cid = f"{action}-{layout:03d}-{version}"
                file = f"{cid}.mp4"
                key = "one" if reuse_video else (layout, action)
                if reuse_video and key in cache:
                    (out / file).write_bytes(cache[key])
                else:
                    write_mp4(out / file, (draw_frame(poses[i], size) for i in idx), fps=fps)
                    cache[key] = (out / file).read_bytes()
                clips.append({"id": cid, "file": file, "action": action, "sentence": sentence_for(action),
                              "layout": layout, "agent": agent, "model_version": version, "view": "topdown",
                              "frames": frames, "progress": round(float(rng.uniform(0.2, 1.0)), 3),
                              "evaluator": float(rng.choice([0.0, 0.5, 1.0])), "trajectory": demo.to_json()})
    manifest = out / "manifest.json"
    write_json(manifest, {"format": FORMAT, "clips": clips})
    return manifest
