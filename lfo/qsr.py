"""``python -m lfo.qsr trajectories=FILE [argd.close=1.2 qtc=0.002 orient.aligned=15 touch=0.05 ...] [out=FILE]``.

Prints the per-frame qualitative relations of each trajectory (A = moving block, B = static
block) as a JSON list of ``lfo.qsr/1`` objects, in QSRLib's vocabulary, so users can inspect
and cross-check them (``../shared/docs/formats.md``). Captured (frames) and performed (steps)
trajectories are both accepted; steps are interpolated to frames first.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from lfo.core.demonstration import load_trajectories
from lfo.features.qsr import QSRParams, relations
from lfo.pipeline.commands import run_command
from lfo.utils import atomic
from lfo.utils.errors import InputError


def qsr_objects(path: str | Path, params: QSRParams) -> list[dict]:
    """The ``lfo.qsr/1`` objects for every trajectory in ``path``."""
    out = []
    for i, demo in enumerate(load_trajectories(path)):
        rel = relations(demo.poses(), demo.moving, demo.block_size, params)
        out.append({"format": rel.pop("format"), "index": i, **rel})
    return out


def main(cfg: DictConfig) -> int:
    """Compute and print (or write) the relations; see the module docstring."""
    if cfg.get("trajectories") in (None, ""):
        raise InputError("trajectories=FILE is required (a lfo.trajectory/1 JSON file)")
    params = QSRParams.from_mapping(OmegaConf.to_container(cfg, resolve=True))
    path = Path(str(cfg.trajectories)).expanduser()
    objects = qsr_objects(path if path.is_absolute() else Path.cwd() / path, params)
    if cfg.get("out"):
        out = Path(str(cfg.out)).expanduser()
        atomic.write_json(out if out.is_absolute() else Path.cwd() / out, objects, indent=None)
        print(f"wrote {len(objects)} lfo.qsr/1 objects to {out}", file=sys.stderr)
    else:
        sys.stdout.write(json.dumps(objects, allow_nan=False) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(run_command("qsr", main))
