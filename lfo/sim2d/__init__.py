"""The 2-D simulator: a table, two square blocks, legal straight slides, frames at capture rate."""

from lfo.sim2d.simulator import Sim2D, measure_speed
from lfo.sim2d.table import Table, random_layout, random_layouts

__all__ = ["Sim2D", "Table", "measure_speed", "random_layout", "random_layouts"]
