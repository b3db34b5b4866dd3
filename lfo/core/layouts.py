"""Reader and writer for ``lfo.configs/1``: initial block layouts to perform on."""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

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
    """Read and validate an ``lfo.configs/1`` file; raise InputError naming the file."""
    path = Path(path)
    if not path.is_file():
        raise InputError("no such file", path)
    try:
        data = json.loads(path.read_text(encoding="utf-8-sig"))
    except json.JSONDecodeError as exc:
        raise InputError(f"malformed JSON at line {exc.lineno}: {exc.msg}", path) from None
    if not isinstance(data, dict) or data.get("format", FORMAT) != FORMAT:
        raise InputError(f"expected an object with format {FORMAT!r}", path)
    table = data.get("table", list(TABLE_EXTENT))
    if not (isinstance(table, list) and len(table) == 4 and table[0] < table[2] and table[1] < table[3]):
        raise InputError(f"table: expected [xmin, ymin, xmax, ymax], got {table!r}", path)
    configs = []
    for i, c in enumerate(data.get("configs") or []):
        try:
            blocks = np.asarray(c["blocks"], dtype=float)
        except (KeyError, TypeError, ValueError):
            raise InputError(f"configs[{i}].blocks: expected [[x, y, theta], [x, y, theta]]", path) from None
        if blocks.shape != (2, 3) or not np.all(np.isfinite(blocks)):
            raise InputError(f"configs[{i}].blocks: expected two finite [x, y, theta] poses, got shape {blocks.shape}", path)
        moving = int(c.get("moving", 0))
        if moving not in (0, 1):
            raise InputError(f"configs[{i}].moving: {moving} is not 0 or 1", path)
        configs.append(Layout(blocks, moving))
    if not configs:
        raise InputError("no configs", path)
    return ConfigSet(float(data.get("block_size", BLOCK_SIZE)), tuple(float(v) for v in table), configs)


def save_configs(path: str | os.PathLike, configs: ConfigSet) -> None:
    atomic.write_json(path, configs.to_json())
