"""Capture: ECAT sessions and synthetic captures -> demonstrations on the table plane."""

from lfo.capture.trajectory import Demonstration, Step, load_trajectories, save_trajectories

__all__ = ["Demonstration", "Step", "load_trajectories", "save_trajectories"]
