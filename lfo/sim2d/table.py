"""The table and the blocks on it: extent, block size, and random starting layouts."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lfo.core.constants import BLOCK_SIZE, TABLE_EXTENT
from lfo.core.layouts import Layout
from lfo.sim2d import geometry


@dataclass(frozen=True)
class Table:
    """A rectangular table top ``[xmin, ymin, xmax, ymax]`` (table frame, metres) and the block size."""

    extent: tuple[float, float, float, float] = TABLE_EXTENT
    block_size: float = BLOCK_SIZE

    @property
    def half(self) -> np.ndarray:
        """Half-extents (x, y) of the table."""
        return np.array([(self.extent[2] - self.extent[0]) / 2, (self.extent[3] - self.extent[1]) / 2])

    @property
    def centre(self) -> np.ndarray:
        return np.array([(self.extent[2] + self.extent[0]) / 2, (self.extent[3] + self.extent[1]) / 2])

    def contains(self, poses: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """Whether squares at ``poses`` (..., 3) lie wholly on the table."""
        return geometry.inside_table(poses, self.block_size, self.extent, margin)


def random_layout(rng: np.random.Generator, table: Table = Table(), moving: int = 0,
                  min_dist: float = 2.5, max_dist: float = 4.0, edge: float = 2.0) -> Layout:
    """A random start: both blocks at least ``edge`` block sizes from the table edge, centres
    ``min_dist``..``max_dist`` block sizes apart, random yaws.

    The bounds keep every action performable from the start: a block-wide lane between B and
    the table edge (to go past and around), room to end 1/0.7 times further away, and the two
    not already next to each other.
    """
    bs = table.block_size
    lo = np.array(table.extent[:2]) + edge * bs
    hi = np.array(table.extent[2:]) - edge * bs
    for _ in range(10_000):
        static = rng.uniform(lo, hi)
        ang = rng.uniform(-np.pi, np.pi)
        dist = rng.uniform(min_dist, max_dist) * bs
        mover = static + dist * np.array([np.cos(ang), np.sin(ang)])
        if np.all(mover >= lo) and np.all(mover <= hi):
            yaws = rng.uniform(-np.pi / 4, np.pi / 4, size=2)
            blocks = np.zeros((2, 3))
            blocks[moving] = [*mover, yaws[0]]
            blocks[1 - moving] = [*static, yaws[1]]
            return Layout(blocks, moving)
    raise ValueError(f"table {table.extent} too small for layouts {min_dist}..{max_dist} block sizes apart")


def random_layouts(n: int, seed: int, table: Table = Table(), **kw) -> list[Layout]:
    """``n`` layouts from one seed (the same seed always gives the same layouts)."""
    rng = np.random.default_rng(seed)
    return [random_layout(rng, table, **kw) for _ in range(n)]
