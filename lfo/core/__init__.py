"""The ground floor: the data model every layer shares.

The demonstration and its one loader (:mod:`lfo.core.demonstration`, ``lfo.trajectory/1``),
layouts (:mod:`lfo.core.layouts`, ``lfo.configs/1``), rendered-clip manifests
(:mod:`lfo.core.clips`, ``lfo.clips/1``), the physical constants of the set-up, angles, and
the action names. It imports nothing of lfo but :mod:`lfo.utils`.
"""

from lfo.core.actions import ACTIONS, parse_action, sentence_for
from lfo.core.demonstration import Demonstration, Step, load_trajectories, save_trajectories

__all__ = ["ACTIONS", "Demonstration", "Step", "load_trajectories", "parse_action", "save_trajectories",
           "sentence_for"]
