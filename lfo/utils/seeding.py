"""One seeding call for random, numpy and torch, so runs reproduce from their config."""

from __future__ import annotations

import random

import numpy as np


def seed_everything(seed: int) -> np.random.Generator:
    """Seed python, numpy and (if importable) torch; return a numpy Generator for explicit use."""
    random.seed(seed)
    np.random.seed(seed % (2**32))
    try:
        import torch

        torch.manual_seed(seed)
    except ImportError:  # torch is a core dependency; tolerate its absence in light tools
        pass
    return np.random.default_rng(seed)


def set_threads(n: int | None) -> None:
    """Cap torch's CPU threads (None/0 = torch's default).

    The networks here are small: on a 2-core machine one thread is 3-6x faster than two,
    which spin against each other and against numpy's feature extraction.
    """
    if not n:
        return
    try:
        import torch

        torch.set_num_threads(int(n))
    except ImportError:
        pass
