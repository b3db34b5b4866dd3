"""The embedded default data set: synthetic sessions generated once, then reused from a cache.

``python -m lfo.train`` uses it when the user gives no data. It is generated (a few seconds)
into ``$LFO_CACHE/synthetic-v1-s<seed>`` or, without ``LFO_CACHE``, into
``~/.cache/lfo/synthetic-v1-s<seed>``: first into a temporary folder beside it, then renamed,
so an interrupted run never leaves a half-written set and two runs at once agree on one copy.
Bump :data:`VERSION` when the generator changes what it writes.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

from lfo.synth.sessions import generate_dataset

#: 2: "around" starts 1.6-3.3 block sizes off (was 1.6-2.6), as people did (1.4-3.3);
#: 3: "next to" ends side by side, centres 1.06-1.21 block sizes apart (was up to 1.4; people: 1.0-1.08).
VERSION = 3
#: Performances per action in the default set (one session per action, as the real ones).
N_PER_ACTION = 20
COMPLETE_MARKER = "dataset.json"  # written last by generate_dataset


def cache_root() -> Path:
    """``$LFO_CACHE`` if set, else ``~/.cache/lfo``."""
    env = os.environ.get("LFO_CACHE")
    return Path(env).expanduser() if env else Path.home() / ".cache" / "lfo"


def default_dataset(seed: int = 0, mode: str = "geometric") -> Path:
    """The folder of the default synthetic sessions for ``seed``, generating it if absent.

    Args:
        seed: generator seed; each seed has its own cached folder.
        mode: ``geometric`` (the Kinect camera model: seconds) or ``rendered`` (MuJoCo RGB-D
            frames through cv2.aruco: 12-25 minutes on 2 cores, so it is asked for by name).

    Returns:
        The data set folder (``<Action>/Session1/files.param`` + ``truth.json``, ``markers.json``).
    """
    prefix = "synthetic" if mode == "geometric" else f"synthetic-{mode}"
    target = cache_root() / f"{prefix}-v{VERSION}-s{int(seed)}"
    if (target / COMPLETE_MARKER).is_file():
        return target
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", dir=target.parent))
    try:
        progress = None
        if mode != "geometric":
            from tqdm import tqdm

            def progress(it):
                return tqdm(it, desc=f"default data ({mode})", unit="session")
        generate_dataset(tmp, n_per_action=N_PER_ACTION, seed=int(seed), mode=mode, progress=progress)
        if target.exists() and not (target / COMPLETE_MARKER).is_file():
            shutil.rmtree(target)  # a stale, incomplete copy (not ours to keep)
        try:
            tmp.rename(target)
        except OSError:
            if not (target / COMPLETE_MARKER).is_file():  # lost a race to nobody: a real error
                raise
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
    return target
