"""Capture: readers of recorded sessions and the path from raw markers to demonstrations on the table plane.

Reads ECAT sessions and the 15-class event recordings; fits the table frame, projects the
glyph faces to block poses, cleans them and cuts the annotated demonstrations. It only reads:
synthetic sessions are written by :mod:`lfo.synth`. The demonstration type and its loader live
in :mod:`lfo.core` and are re-exported here for the captures' users.
"""

from lfo.core.demonstration import Demonstration, Step, load_trajectories, save_trajectories

__all__ = ["Demonstration", "Step", "load_trajectories", "save_trajectories"]
