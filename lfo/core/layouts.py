"""Reader and writer for ``lfo.configs/1``: initial block layouts to perform on."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lfo.core import footprints, limits
from lfo.core.constants import BLOCK_SIZE, TABLE_EXTENT
from lfo.utils import atomic
from lfo.utils.errors import InputError

FORMAT = "lfo.configs/1"


@dataclass
class Layout:
    """One initial configuration: both blocks' poses and which one the agent moves."""

    blocks: np.ndarray  # (2, 3)
    moving: int = 0


@dataclass
class ConfigSet:
    block_size: float
    table: tuple[float, float, float, float]
    configs: list[Layout]

    def to_json(self) -> dict:
        return {
            "format": FORMAT, "block_size": self.block_size, "table": list(self.table),
            "configs": [{"blocks": np.asarray(c.blocks).round(6).tolist(), "moving": c.moving} for c in self.configs],
        }


def load_configs(path: str | os.PathLike) -> ConfigSet:
    """Read and validate an ``lfo.configs/1`` file; raise InputError naming the file.

    Policy for bad layouts (docs/limits.md): the whole file is refused, naming the first bad
    configuration (``configs[3]: the blocks overlap``), before any agent or model is loaded, so a
    run never performs on nonsense nor writes half a batch. A layout is bad when its blocks
    overlap, a block's centre is off the table, or a number is not one or out of bounds.
    """
    path = Path(path)
    data = limits.read_json(path)
    if not isinstance(data, dict) or data.get("format", FORMAT) != FORMAT:
        raise InputError(f"expected an object with format {FORMAT!r}", path)
    try:
        return _parse(data)
    except InputError as exc:
        raise InputError(exc.message, path) from None


def _parse(data: dict) -> ConfigSet:
    """The checked ConfigSet of a parsed ``lfo.configs/1`` object (InputErrors name the key)."""
    table = limits.table_extent(data.get("table", list(TABLE_EXTENT)))
    size = limits.number(data.get("block_size", BLOCK_SIZE), "block_size", limits.MIN_BLOCK_SIZE, limits.MAX_BLOCK_SIZE)
    if size >= min(table[2] - table[0], table[3] - table[1]):
        raise InputError(f"block_size: {size:g} m does not fit on the table {list(table)}")
    raw = data.get("configs") or []
    if not isinstance(raw, list):
        raise InputError("configs: expected a list of {blocks, moving}")
    if len(raw) > limits.MAX_CONFIGS:
        raise InputError(f"configs: {len(raw)} layouts is over {limits.MAX_CONFIGS} (docs/limits.md)")
    configs = []
    for i, c in enumerate(raw):
        where = f"configs[{i}]"
        if not isinstance(c, dict):
            raise InputError(f"{where}: expected {{blocks, moving}}")
        try:
            blocks = np.asarray(c.get("blocks"), dtype=float)
        except (TypeError, ValueError):
            raise InputError(f"{where}.blocks: expected [[x, y, theta], [x, y, theta]]") from None
        if blocks.shape != (2, 3) or not np.all(np.isfinite(blocks)):
            raise InputError(f"{where}.blocks: expected two finite [x, y, theta] poses, got shape {blocks.shape}")
        moving = limits.number(c.get("moving", 0), f"{where}.moving", 0, 1, integer=True)
        off = ~((table[0] <= blocks[:, 0]) & (blocks[:, 0] <= table[2]) & (table[1] <= blocks[:, 1]) & (blocks[:, 1] <= table[3]))
        if off.any():
            k = int(np.flatnonzero(off)[0])
            raise InputError(f"{where}.blocks[{k}]: ({blocks[k, 0]:g}, {blocks[k, 1]:g}) is off the table {list(table)}")
        if bool(footprints.overlap(blocks[0], blocks[1], size)):
            raise InputError(f"{where}: the blocks overlap (block_size {size:g} m)")
        configs.append(Layout(blocks, moving))
    if not configs:
        raise InputError("no configs")
    return ConfigSet(size, table, configs)


def save_configs(path: str | os.PathLike, configs: ConfigSet) -> None:
    atomic.write_json(path, configs.to_json())
