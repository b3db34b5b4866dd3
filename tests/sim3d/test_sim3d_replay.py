"""Replays of captured sessions: the fitted camera sees both cubes and the table."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lfo.capture.demos import load_captures
from lfo.sim3d.fit import camera_from_frame, fit_scene, states_of
from lfo.sim3d.render import Renderer
from lfo.synth.sessions import simulate_session, write_synthetic_session
from lfo.utils.errors import InputError


@pytest.fixture(scope="module")
def synthetic_session(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("synth") / "SlidePast" / "Session1"
    return write_synthetic_session(folder, simulate_session("past", 2, np.random.default_rng(5)))


def _check_in_frame(capture, demo, width=320, height=240):
    scene = fit_scene(capture.frame, demo.block_size)
    with Renderer(scene, width, height) as r:
        for qpos in states_of(scene, demo.frames)[:: max(1, len(demo.frames) // 10)]:
            scene.data.qpos[:] = qpos
            import mujoco

            mujoco.mj_kinematics(scene.model, scene.data)
            uv = r.project([scene.block_pos(0), scene.block_pos(1)])
            assert np.all(np.isfinite(uv)), "a cube is behind the camera"
            assert np.all((uv >= 0) & (uv < [width, height])), f"a cube projects out of frame: {uv}"
        x0, y0, x1, y1 = capture.frame.extent
        grid = np.array([[x, y, 0.0] for x in np.linspace(x0, x1, 5) for y in np.linspace(y0, y1, 5)])
        uv = r.project(grid)
        inside = np.isfinite(uv).all(axis=1) & np.all((uv >= 0) & (uv < [width, height]), axis=1)
        assert inside.mean() >= 0.3, f"only {inside.mean():.0%} of the table top is in frame"
        img = r.rgb()
        assert img.std() > 10


def test_synthetic_session_in_frame(synthetic_session):
    result = load_captures(synthetic_session)
    _check_in_frame(result.sessions[0], result.demos[0])


@pytest.mark.shared_data
@pytest.mark.parametrize("session", ["SlideAround/Session1", "SlidePast/Session1"])
def test_real_session_in_frame(shared_data, session):
    result = load_captures(shared_data / "ecat" / session)
    for demo in result.demos[::9]:
        _check_in_frame(result.sessions[0], demo)


def test_table_that_cannot_be_fitted_is_refused():
    class Below:  # a plane fit that put the camera under the table
        camera_position = np.array([0.0, -1.0, -0.5])
        camera_rotation = np.eye(3)
        extent = (-0.76, -0.76, 0.76, 0.76)

    with pytest.raises(InputError, match="cannot be fitted"):
        camera_from_frame(Below())


@pytest.mark.slow
def test_replay_command_writes_clip(synthetic_session, tmp_path):
    import imageio.v2 as imageio

    out = tmp_path / "replay.mp4"
    proc = subprocess.run([sys.executable, "-m", "lfo.replay", f"path={synthetic_session.parent}", "annotation=a1",
                           f"out={out}", "topdown=true", "margin=0", "width=320", "height=240"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=120, env={**os.environ})
    assert proc.returncode == 0, proc.stderr
    demo = next(d for d in load_captures(synthetic_session, margin=0).demos if d.source["annotation"] == "a1")
    frames = [f for f in imageio.get_reader(out)]
    assert len(frames) == len(demo.frames)
    assert frames[0].shape == (240, 320 + 240, 3)
    bad = subprocess.run([sys.executable, "-m", "lfo.replay", f"path={synthetic_session.parent}", "annotation=zz",
                          f"out={tmp_path / 'bad.mp4'}"], cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1 and "a1" in bad.stderr
    assert not (tmp_path / "bad.mp4").exists()
