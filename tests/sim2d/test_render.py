import imageio.v2 as imageio
import numpy as np

from lfo.core.demonstration import Step
from lfo.sim2d import Sim2D
from lfo.sim2d.render import MOVER_RGB, STATIC_RGB, render_frame, write_clip


def _has_colour(img, rgb, tol=8):
    return np.any(np.all(np.abs(img.astype(int) - rgb) <= tol, axis=-1))


def test_frame_shows_table_edge_blocks_and_caption():
    poses = np.array([[-0.3, 0.0, 0.2], [0.3, 0.1, 0.0]])
    img = render_frame(poses, (-0.762, -0.762, 0.762, 0.762), 0.1524, 0, "Slide A around B")
    assert img.dtype == np.uint8 and img.ndim == 3 and img.shape[0] % 2 == 0
    assert _has_colour(img, MOVER_RGB) and _has_colour(img, STATIC_RGB)
    blank = render_frame(poses, (-0.762, -0.762, 0.762, 0.762), 0.1524, 0, None)
    assert np.any(img[:40] != blank[:40])  # the caption is drawn above the table


def test_clip_is_h264_mp4(tmp_path):
    sim = Sim2D(speed=0.5)
    d = sim.demonstration(np.array([[-0.3, 0.0, 0.0], [0.3, 0.0, 0.0]]), 0, [Step(0, (-0.3, 0.4, 0.3))],
                          action="around", sentence="Slide A around B")
    n = write_clip(tmp_path / "c.mp4", d, hold=2)
    assert n == len(d.poses()) + 2
    reader = imageio.get_reader(tmp_path / "c.mp4")
    meta = reader.get_meta_data()
    assert "h264" in str(meta.get("codec", "")).lower()
    assert sum(1 for _ in reader) == n
