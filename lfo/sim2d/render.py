"""Top-down RGB frames of the table (edge, both blocks, the sentence) and MP4 clips of them."""

from __future__ import annotations

import os
from typing import Sequence

import cv2
import numpy as np

from lfo.core.demonstration import Demonstration
from lfo.sim2d.geometry import corners
from lfo.utils.video import write_mp4

TABLE_RGB = (222, 196, 150)
EDGE_RGB = (90, 60, 30)
FLOOR_RGB = (245, 245, 245)
MOVER_RGB = (214, 69, 54)
STATIC_RGB = (52, 102, 196)


def render_frame(poses: np.ndarray, table, block_size: float, moving: int = 0, sentence: str | None = None,
                 size: int = 480, progress: float | None = None, labels: Sequence[str] = ("A", "B"),
                 trail: np.ndarray | None = None) -> np.ndarray:
    """One frame ``(H, W, 3)`` uint8: table top with its edge, both squares, caption above.

    Args:
        poses: ``(2, 3)`` poses of both blocks (table frame).
        table: ``[xmin, ymin, xmax, ymax]``.
        block_size: side of the squares (m).
        moving: index of the moving block (drawn red; the static one blue).
        sentence: caption (e.g. "Slide A around B").
        size: width in pixels (the table is drawn square-pixelled inside it).
        progress: if given, a bar and value under the table.
        labels: names written on (moving, static) blocks.
        trail: optional ``(T, 2)`` past positions of the moving block, drawn as a thin line.
    """
    pad, caption_h, foot_h = 16, 40, 28
    w = size - 2 * pad
    scale = w / max(table[2] - table[0], table[3] - table[1])
    th = int(round((table[3] - table[1]) * scale))
    img = np.full((caption_h + th + 2 * pad + foot_h, size, 3), FLOOR_RGB, np.uint8)
    img = img[: img.shape[0] - img.shape[0] % 2]

    def px(xy: np.ndarray) -> np.ndarray:
        x = pad + (xy[..., 0] - table[0]) * scale
        y = caption_h + pad + (table[3] - xy[..., 1]) * scale  # +y up on screen
        return np.stack([x, y], -1)

    x0, y0 = px(np.array([table[0], table[3]]))
    x1, y1 = px(np.array([table[2], table[1]]))
    cv2.rectangle(img, (int(x0), int(y0)), (int(x1), int(y1)), TABLE_RGB, -1)
    cv2.rectangle(img, (int(x0), int(y0)), (int(x1), int(y1)), EDGE_RGB, 3)
    if trail is not None and len(trail) > 1:
        pts = np.round(px(np.asarray(trail)[:, :2]) * 4).astype(np.int32)
        cv2.polylines(img, [pts], False, (160, 110, 100), 1, cv2.LINE_AA, shift=2)
    poses = np.asarray(poses, float)
    for idx in (1 - moving, moving):
        c = np.round(px(corners(poses[idx], block_size)) * 4).astype(np.int32)
        colour = MOVER_RGB if idx == moving else STATIC_RGB
        cv2.fillPoly(img, [c], colour, cv2.LINE_AA, shift=2)
        cv2.polylines(img, [c], True, (30, 30, 30), 1, cv2.LINE_AA, shift=2)
        label = labels[0] if idx == moving else labels[1]
        cx, cy = px(poses[idx, :2])
        (tw, tht), _ = cv2.getTextSize(label, cv2.FONT_HERSHEY_SIMPLEX, 0.5, 1)
        cv2.putText(img, label, (int(cx - tw / 2), int(cy + tht / 2)), cv2.FONT_HERSHEY_SIMPLEX, 0.5,
                    (255, 255, 255), 1, cv2.LINE_AA)
    if sentence:
        cv2.putText(img, sentence[:60], (pad, 27), cv2.FONT_HERSHEY_SIMPLEX, 0.7, (20, 20, 20), 2, cv2.LINE_AA)
    if progress is not None:
        yb = caption_h + th + 2 * pad + 4
        cv2.rectangle(img, (pad, yb), (pad + w, yb + 12), (210, 210, 210), -1)
        cv2.rectangle(img, (pad, yb), (pad + int(w * float(np.clip(progress, 0, 1))), yb + 12), (70, 160, 90), -1)
        cv2.putText(img, f"progress {progress:.2f}", (pad + 4, yb + 10), cv2.FONT_HERSHEY_SIMPLEX, 0.38,
                    (20, 20, 20), 1, cv2.LINE_AA)
    return img


def render_demo_frames(demo: Demonstration, progress: np.ndarray | None = None, size: int = 480,
                       labels: Sequence[str] | None = None) -> list[np.ndarray]:
    """All frames of a demonstration (its dense poses), captioned with its sentence."""
    poses = demo.poses()
    names = labels or ("A", "B")
    out = []
    for t in range(len(poses)):
        p = None if progress is None else float(progress[min(t, len(progress) - 1)])
        out.append(render_frame(poses[t], demo.table, demo.block_size, demo.moving, demo.sentence, size, p, names,
                                trail=poses[: t + 1, demo.moving]))
    return out


def write_clip(path: str | os.PathLike, demo: Demonstration, progress: np.ndarray | None = None,
               size: int = 480, hold: int = 15) -> int:
    """Write a browser-playable H.264 MP4 of ``demo`` (top-down), holding the last frame ``hold`` frames.

    Returns the number of frames written.
    """
    frames = render_demo_frames(demo, progress, size)
    frames += [frames[-1]] * hold
    return write_mp4(path, frames, fps=demo.fps)
