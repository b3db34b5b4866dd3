"""Offscreen frames show the cubes where they project; clips decode with the expected frames."""

from __future__ import annotations

import numpy as np
import pytest

from lfo.core.demonstration import Step
from lfo.sim3d.physics import execute_plan
from lfo.sim3d.render import Renderer, caption, render_states, topdown, write_clip
from lfo.sim3d.scene import Scene


@pytest.fixture(scope="module")
def scene() -> Scene:
    sc = Scene.build()
    sc.reset([[0.25, 0.1, 0.3], [-0.3, -0.15, -0.2]])
    return sc


@pytest.fixture(scope="module")
def renderer(scene):
    with Renderer(scene, 320, 240) as r:
        yield r


def test_cubes_visible_where_they_project(scene, renderer):
    img = renderer.rgb()
    assert img.shape == (240, 320, 3) and img.std() > 10, "blank frame"
    table_uv = renderer.project([[0.0, -0.45, 0.0]])[0]
    table_px = img[int(table_uv[1]), int(table_uv[0])].astype(int)
    for b, band in enumerate(((255, 170, 60), (70, 150, 255))):
        uv = renderer.project([scene.block_pos(b)])[0]
        assert 0 <= uv[0] < 320 and 0 <= uv[1] < 240, f"cube {b} out of frame at {uv}"
        # The cube's face around its projected centre looks unlike the table top.
        patch = img[int(uv[1]) - 4: int(uv[1]) + 5, int(uv[0]) - 4: int(uv[0]) + 5].reshape(-1, 3).astype(int)
        assert np.abs(patch - table_px).sum(axis=1).max() > 80, f"cube {b} not drawn at its projection"


def test_depth_matches_geometry(scene, renderer):
    depth = renderer.depth()
    pos, rot = renderer.camera_pose()
    top = scene.block_pos(0) + [0, 0, 0.0762]  # centre of the cube's top face
    uv = renderer.project([top])[0]
    expected = -((top - pos) @ rot)[2]
    assert depth[int(round(uv[1])), int(round(uv[0]))] == pytest.approx(expected, abs=0.01)


def test_caption_and_topdown():
    img = np.zeros((120, 160, 3), np.uint8)
    out = caption(img, "Slide A around B")
    assert out[-10:].max() == 255 and out[:60].max() == 0
    view = topdown([[0.2, 0.1, 0.3], [-0.3, 0.0, 0.0]], (-0.762, -0.762, 0.762, 0.762), 0.1524, moving=0, size=100)
    assert view.shape == (100, 100, 3)
    assert (np.abs(view.astype(int) - [255, 170, 60]).sum(axis=2) < 10).any()


def test_clip_decodes_with_expected_frames(tmp_path, scene, renderer):
    import imageio.v2 as imageio

    states = []
    execute_plan(scene, [[0.25, 0.1, 0.0], [-0.3, -0.15, 0.0]], [Step(0, (0.25, 0.2, 0.0))], park=False,
                 on_frame=lambda sc: states.append(sc.data.qpos.copy()))
    states = states[::4]  # keep the test short: every 4th frame
    out = tmp_path / "clip.mp4"
    n = write_clip(out, render_states(renderer, states, "Slide A away from B", inset=True, moving=0))
    assert n == len(states) > 5
    frames = [f for f in imageio.get_reader(out)]
    assert len(frames) == n and frames[0].shape == (240, 320, 3)


def test_no_partial_clip_on_failure(tmp_path, scene, renderer):
    def broken():
        yield renderer.rgb()
        raise RuntimeError("renderer died")

    out = tmp_path / "clip.mp4"
    with pytest.raises(RuntimeError):
        write_clip(out, broken())
    assert list(tmp_path.iterdir()) == [], "a failed clip must leave nothing behind"
