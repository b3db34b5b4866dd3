"""The qualitative grid: one cell per scene equals that cell of the whole grid; no cell touches B."""

import numpy as np

from lfo.sim2d import Sim2D, random_layouts
from lfo.sim2d.geometry import gap
from lfo.sim2d.grid import QualitativeGrid


def test_one_cell_per_scene_equals_the_whole_grids_cell():
    grid = QualitativeGrid()
    statics = np.array([lay.blocks[1] for lay in random_layouts(40, 2)], float)
    cells = np.random.default_rng(0).integers(0, len(grid), 40)
    want = np.stack([grid.targets(s)[c] for s, c in zip(statics, cells)])
    np.testing.assert_allclose(grid.targets_of(statics, cells), want, atol=1e-12)


def test_every_cell_keeps_its_gap_from_the_static_block():
    grid, sim = QualitativeGrid(), Sim2D()
    static = np.array([0.05, -0.1, 0.3])
    t = grid.targets(static)
    g = gap(t, np.broadcast_to(static, t.shape), sim.block_size) / sim.block_size
    ring = grid.cells()[:, 1]
    np.testing.assert_allclose(g[ring == 0].min(), 0.25, atol=0.05)  # the inner ring: a quarter block apart
    assert g.min() > 0.2
