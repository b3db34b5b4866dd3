"""``python -m lfo.synth out=DIR [n=20 seed=0 mode=geometric|rendered style=shared overwrite=false]``: synthetic ECAT sessions.

A scripted performer seen through a Kinect-like camera (:mod:`lfo.synth.sessions`), written
first into a temporary folder beside ``out`` and renamed when complete.
"""

from __future__ import annotations

import json
import shutil
import tempfile
from pathlib import Path

from lfo.pipeline.commands import run_command
from lfo.synth.sessions import generate_dataset
from lfo.utils.errors import InputError


def main(cfg) -> int:
    """``python -m lfo.synth out=DIR n=20 seed=0 mode=geometric [overwrite=true]``."""
    from tqdm import tqdm

    if not cfg.out:
        raise InputError("out=DIR is required (the folder to write the sessions into)")
    out = Path(str(cfg.out)).expanduser().resolve()
    try:
        n, seed = int(cfg.n), int(cfg.seed)
    except (TypeError, ValueError):
        raise InputError(f"n={cfg.n!r} and seed={cfg.seed!r} must be integers") from None
    if out.exists() and (not out.is_dir() or any(out.iterdir())):
        if not (cfg.overwrite and (out / "dataset.json").is_file()):
            raise InputError("exists and is not an empty folder (overwrite=true replaces an earlier synthetic set)",
                             out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        paths = generate_dataset(tmp, n, seed, str(cfg.mode), progress=lambda j: tqdm(j, desc="synth", unit="session"),
                                 style=str(cfg.style))
        if out.exists():
            shutil.rmtree(out)
        tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    frames = sum(json.loads((out / p.parent.relative_to(tmp) / "truth.json").read_text())["length"] for p in paths)
    print(f"wrote {len(paths)} sessions ({n} performances per action, {frames} frames) to {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(run_command("synth", main))
