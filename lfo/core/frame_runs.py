"""Which frames of a take were seen: runs of frames, and the share of a span the mover was seen in.

Why runs: a capture records per frame whether a block's pose was observed or filled
(:class:`lfo.capture.cleaning.CleanResult`), and a take's ``source["filled"]`` keeps that as
inclusive ``[first, last]`` frame runs per block name (frames of the take), short enough to sit
in ``lfo.trajectory/1``. A take whose mover was seen in under :data:`MOSTLY_FILLED` of its
span's frames is *mostly filled*: its path is more the filler's guess than the performer's.
"""

from __future__ import annotations

from typing import Iterable

import numpy as np

#: Seen share of the span below which a take counts as mostly filled.
MOSTLY_FILLED = 0.3


def runs(mask: np.ndarray) -> list[list[int]]:
    """Inclusive ``[first, last]`` frame runs where ``mask`` is True."""
    m = np.concatenate([[False], np.asarray(mask, bool), [False]])
    edges = np.flatnonzero(np.diff(m.astype(np.int8)))
    return [[int(a), int(b) - 1] for a, b in zip(edges[::2], edges[1::2])]


def runs_to_mask(frame_runs: Iterable[Iterable[int]], length: int) -> np.ndarray:
    """Inverse of :func:`runs`: a (length,) bool mask (runs past ``length`` clipped)."""
    mask = np.zeros(length, bool)
    for a, b in frame_runs:
        mask[max(0, int(a)): max(0, int(b) + 1)] = True
    return mask


def filled_mask(demo, block: int | None = None) -> np.ndarray | None:
    """(T,) True where ``block`` (default the mover) of a captured take was filled, not seen;
    None for a take with no such record (scripted, agents', older files)."""
    filled = (demo.source or {}).get("filled") if demo.frames is not None else None
    if not isinstance(filled, dict):
        return None
    block = demo.moving if block is None else block
    name = demo.names[block] if demo.names and block < len(demo.names) else None
    if name not in filled:
        return None
    return runs_to_mask(filled[name], len(demo.frames))


def seen_share(demo) -> float | None:
    """The share of the span's frames in which the mover was seen (None without a record)."""
    mask = filled_mask(demo)
    if mask is None:
        return None
    src = demo.source or {}
    span, f0 = src.get("span"), int(src.get("frame0", 0))
    a, b = (0, len(mask) - 1) if not span else (max(0, span[0] - f0), min(len(mask) - 1, span[1] - f0))
    if b < a:
        return None
    return float(1.0 - mask[a: b + 1].mean())


def mostly_filled(demo) -> bool:
    """Whether the take's mover was seen in under :data:`MOSTLY_FILLED` of its span."""
    share = seen_share(demo)
    return share is not None and share < MOSTLY_FILLED
