"""``lfo/Slide3D-v1``: ``lfo/Slide3D-v0`` (MuJoCo physics) with progress read once the cubes rest.

Everything is ``lfo/Slide3D-v0``'s (:mod:`lfo.envs.slide3d_v0` is the spec) except when progress
is read: at the start and after each move, after :data:`lfo.envs.slide2d_v1.SETTLE` frames of
the scene at rest, as in ``lfo/Slide2D-v1`` (which says why).
"""

from __future__ import annotations

from lfo.envs.slide2d_v1 import SETTLE
from lfo.envs.slide3d_v0 import Slide3DEnv as Slide3DEnvV0


class Slide3DEnv(Slide3DEnvV0):
    """``lfo/Slide3D-v0`` with ``settle`` = :data:`~lfo.envs.slide2d_v1.SETTLE` by default."""

    def __init__(self, *args, settle: int = SETTLE, **kwargs):
        super().__init__(*args, settle=settle, **kwargs)
