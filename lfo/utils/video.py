"""H.264 MP4 clips that play in a browser (yuv420p, even dimensions), written atomically."""

from __future__ import annotations

import os
from typing import Iterable

import numpy as np

from lfo.utils.atomic import atomic_path


def write_mp4(path: str | os.PathLike, frames: Iterable[np.ndarray], fps: float = 30) -> int:
    """Encode RGB uint8 frames (H, W, 3) as H.264 MP4 at ``fps``; return the frame count.

    Uses imageio-ffmpeg's bundled ffmpeg with ``libx264`` and ``yuv420p`` (what browsers play)
    and ``+faststart`` so a browser can start playing before the whole file has arrived.
    """
    import imageio.v2 as imageio

    count = 0
    with atomic_path(path, suffix=".mp4") as tmp:
        writer = imageio.get_writer(
            tmp, format="FFMPEG", mode="I", fps=fps, codec="libx264", pixelformat="yuv420p",
            macro_block_size=2, ffmpeg_params=["-movflags", "+faststart", "-crf", "23"],
            ffmpeg_log_level="error",
        )
        proc = None
        try:
            for frame in frames:
                frame = np.asarray(frame, dtype=np.uint8)
                h, w = frame.shape[:2]
                if h % 2 or w % 2:
                    frame = frame[: h - h % 2, : w - w % 2]
                writer.append_data(frame)
                proc = proc or _encoder(writer)
                count += 1
        finally:
            writer.close()
            if proc is not None and proc.poll() is None:  # killed on an interrupt, not waited for:
                proc.kill()  # wait, or ffmpeg's +faststart pass may write the file again after its removal
                proc.wait()
        if count == 0:
            raise ValueError(f"{path}: no frames to write")
    return count


def _encoder(writer):
    """The ffmpeg process behind an imageio writer (None if imageio's internals differ)."""
    frame = getattr(getattr(writer, "_write_gen", None), "gi_frame", None)
    return frame.f_locals.get("p") if frame is not None else None
