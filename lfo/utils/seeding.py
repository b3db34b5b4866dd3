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
