"""The qualitative grid of target poses around the static block (the discrete move space).

Cells are (sector, ring, yaw bin): 8 sectors at multiples of 45° in the static block's own
frame, rings given as *gaps* between the footprints (coarser further out), and yaw bins relative
to the static block. A ring's centre distance is the two squares' extents along the sector's
direction plus the gap, so no cell overlaps the static block (the original's inner ring of
centre distances always collided).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from lfo.core.angles import wrap_quarter
from lfo.core.constants import BLOCK_SIZE
from lfo.sim2d.geometry import support

SECTORS = 8
RINGS = (0.25, 0.75, 1.5, 3.0, 5.0)  # gaps in block sizes
YAWS = (0.0, math.pi / 8, -math.pi / 8, -math.pi / 4)  # relative to the static block


@dataclass(frozen=True)
class QualitativeGrid:
    """Discrete targets around the static block: ``len(grid)`` = sectors x rings x yaw bins."""

    sectors: int = SECTORS
    rings: tuple[float, ...] = RINGS
    yaws: tuple[float, ...] = YAWS
    block_size: float = BLOCK_SIZE

    def __len__(self) -> int:
        return self.sectors * len(self.rings) * len(self.yaws)

    def cells(self) -> np.ndarray:
        """``(n, 3)`` integer (sector, ring, yaw bin) of each cell index."""
        s, r, y = np.meshgrid(np.arange(self.sectors), np.arange(len(self.rings)), np.arange(len(self.yaws)),
                              indexing="ij")
        return np.stack([s.ravel(), r.ravel(), y.ravel()], 1)

    def targets(self, static: np.ndarray) -> np.ndarray:
        """Target poses ``(n, 3)`` of every cell around a static block at pose ``static``."""
        return self.targets_of(np.broadcast_to(np.asarray(static, float), (len(self), 3)), np.arange(len(self)))

    def targets_of(self, statics: np.ndarray, cells: np.ndarray) -> np.ndarray:
        """Target poses ``(N, 3)`` of one cell ``cells[i]`` around each of ``statics`` ``(N, 3)``
        (``targets(statics[i])[cells[i]]``, without building every cell of every scene)."""
        statics = np.asarray(statics, float).reshape(-1, 3)
        c = self.cells()[np.asarray(cells, int).reshape(-1)]
        ang = statics[:, 2] + c[:, 0] * (2 * math.pi / self.sectors)
        yaw = wrap_quarter(statics[:, 2] + np.asarray(self.yaws)[c[:, 2]])
        gap = np.asarray(self.rings)[c[:, 1]] * self.block_size
        dist = support(ang, statics[:, 2], self.block_size) + support(ang, yaw, self.block_size) + gap
        xy = statics[:, :2] + dist[:, None] * np.stack([np.cos(ang), np.sin(ang)], 1)
        return np.column_stack([xy, yaw])

    def target(self, static: np.ndarray, index: int) -> np.ndarray:
        """The target pose of one cell."""
        return self.targets(static)[int(index)]
