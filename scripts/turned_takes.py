#!/usr/bin/env python
"""How much a progress model's final progress moves when a real take is turned, shifted or mirrored.

``python scripts/turned_takes.py --models DIR [--data ../shared/data/ecat] [--copies 3] [--tolerance 0.02]``

``DIR`` is a protocol seed folder (``scripts/generalisation.py --out OUT`` writes ``OUT/seed<k>``:
``progress/`` and ``others/<action>/progress/``) or a folder of ``<action>/progress`` models. Every
captured take of the action is scored as captured, then ``--copies`` times turned by a random
angle about the static cube and shifted up to 0.2 m, and as many times also mirrored. Prints, per
action, the median and largest change of final progress and the share of copies within
``--tolerance``. The actions are relations between the cubes, so a model should not care.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def model_dirs(root: Path) -> dict[str, Path]:
    """Each action's progress model folder under ``root``."""
    from lfo.core.actions import ACTIONS
    from lfo.models.progress import ProgressModel

    found = {}
    for sub in [root / "progress", *sorted((root / "others").glob("*/progress")), *sorted(root.glob("*/progress"))]:
        if (sub / "model.json").is_file():
            found.setdefault(ProgressModel.load(sub).action, sub)
    missing = [a for a in ACTIONS if a not in found]
    if missing:
        print(f"note: no model for {', '.join(missing)} under {root}", file=sys.stderr)
    return found


def changes(model, takes, copies: int, mirror: bool, rng: np.random.Generator) -> np.ndarray:
    """|final progress of a moved copy - of the take|, for ``copies`` copies of every take."""
    from lfo.models.datasets import rigid_transform

    base = model.final_progress(takes)
    out = []
    for _ in range(copies):
        moved = []
        for d in takes:
            p = d.poses()
            angle, shift = rng.uniform(-np.pi, np.pi), rng.uniform(-0.2, 0.2, 2)
            q = rigid_transform(p, angle, shift, mirror, p[0, 1 - d.moving, :2])
            moved.append(dataclasses.replace(d, frames=q, start=q[0].copy(), steps=None))
        out.append(np.abs(model.final_progress(moved) - base))
    return np.concatenate(out)


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--models", required=True)
    ap.add_argument("--data", default=str(REPO.parent / "shared" / "data" / "ecat"))
    ap.add_argument("--copies", type=int, default=3)
    ap.add_argument("--tolerance", type=float, default=0.02)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    import torch

    from lfo.capture.demos import load_captures
    from lfo.models.progress import ProgressModel

    torch.set_num_threads(1)
    found = model_dirs(Path(args.models)) if Path(args.models).is_dir() else {}
    if not found:
        print(f"error: {args.models}: no progress models (expected progress/, others/<action>/progress/ "
              "or <action>/progress/ with model.json)", file=sys.stderr)
        return 2
    demos = load_captures(args.data).demos
    rng = np.random.default_rng(args.seed)
    rows = {}
    for action, folder in found.items():
        model = ProgressModel.load(folder)
        takes = [dataclasses.replace(d, frames=d.poses(), steps=None) for d in demos if d.action == action]
        row = {"takes": len(takes), "features": model.encoder.feature_set}
        for name, mirror in (("turned", False), ("mirrored", True)):
            dev = changes(model, takes, args.copies, mirror, rng)
            row[name] = {"median": float(np.median(dev)), "max": float(dev.max()),
                         "within": float(np.mean(dev <= args.tolerance))}
        rows[action] = row
        print(f"{action:8s} {row['features']:10s} " + "  ".join(
            f"{k}: median {row[k]['median']:.4f} max {row[k]['max']:.3f} within {args.tolerance} {row[k]['within']:.2f}"
            for k in ("turned", "mirrored")), flush=True)
    print(json.dumps(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
