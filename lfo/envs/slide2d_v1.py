"""``lfo/Slide2D-v1``: ``lfo/Slide2D-v0`` with progress read once the block has come to rest.

Everything is ``lfo/Slide2D-v0``'s (:mod:`lfo.envs.slide2d_v0` is the spec: action and
observation spaces, reward, episode end, arguments) except when progress is read. At the start
and after each move, the progress model is run on ``settle`` (6) more frames of the scene at
rest, on a copy of its state, and that value is the step's progress: in the reward
(``progress_after - progress_before``), the observation, ``info["progress"]`` and the
termination test. The episode itself goes on from the move's own last frame, so rest frames
never pile up in the trajectory.

Why: a learned progress model reads a performance's result after it has come to rest -- it was
trained on captures that end in rest frames, and the search agents read each candidate move
after :data:`lfo.agents.scoring.SETTLE` = 6 frames. v0 read it at the move's last frame, and at
the start on the layout's single frame, which no training sequence starts with: the real-data
models said 0.24-0.33 there on random layouts (0.00-0.02 after six frames of rest), so v0's
first move was rewarded against a start value that was not there. For the geometric
:class:`~lfo.sim2d.rule_progress.RuleProgress` the two versions agree.
"""

from __future__ import annotations

from lfo.envs.slide2d_v0 import Slide2DEnv as Slide2DEnvV0

#: Frames of rest after the start and after each move before progress is read; the search agents
#: read their candidate moves after the same rest (:mod:`lfo.agents.scoring` takes it from here
#: and says why 6).
SETTLE = 6


class Slide2DEnv(Slide2DEnvV0):
    """``lfo/Slide2D-v0`` with ``settle`` = :data:`SETTLE` by default (see the module docstring)."""

    def __init__(self, *args, settle: int = SETTLE, **kwargs):
        super().__init__(*args, settle=settle, **kwargs)
