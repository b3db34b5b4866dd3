"""EGL, exercised: the same clip drawn with EGL (Mesa's software EGL on a machine without a GPU) and
OSMesa, frame for frame within a small tolerance; EGL's shadows drawn; and the backend a Ray task
is given (EGL where it was granted a GPU)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lfo.pipeline.cluster.session import gl_env

DRAW = """
import sys, numpy as np
from lfo.sim3d.render import Renderer, render_states, write_clip
from lfo.sim3d.scene import Scene
import imageio.v3 as iio
scene = Scene.build()
start = np.array([[-0.15, 0.05, 0.3], [0.12, -0.02, 0.0]])
states = []
for t in np.linspace(0, 1, 12):
    poses = start.copy(); poses[0, 0] += 0.18 * t; poses[0, 2] += 0.6 * t
    scene.set_blocks(poses); states.append(scene.data.qpos.copy())
with Renderer(scene, 160, 120, shadows=sys.argv[2] == "shadows") as r:
    frames = list(render_states(r, states, "slide it closer", inset=True, moving=0))
write_clip(sys.argv[1] + ".mp4", iter(frames), fps=30)
np.save(sys.argv[1] + ".npy", np.stack(frames))
"""


def draw(tmp_path: Path, backend: str, shadows: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """The 12 frames drawn under ``backend`` (raw, and decoded from the H.264 clip it wrote)."""
    import imageio.v3 as iio

    stem = tmp_path / f"{backend}-{'shadows' if shadows else 'flat'}"
    env = {**os.environ, "MUJOCO_GL": backend, "PYOPENGL_PLATFORM": backend}
    r = subprocess.run([sys.executable, "-c", DRAW, str(stem), "shadows" if shadows else "flat"], env=env,
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    return np.load(f"{stem}.npy"), iio.imread(f"{stem}.mp4")


@pytest.mark.slow
def test_egl_and_osmesa_draw_the_same_clip(tmp_path):
    egl, egl_clip = draw(tmp_path, "egl")
    osm, osm_clip = draw(tmp_path, "osmesa")
    assert egl.shape == osm.shape == (12, 120, 160, 3)
    diff = np.abs(egl.astype(int) - osm)
    assert diff.max() <= 8 and diff.mean() <= 0.5, (diff.max(), diff.mean())
    assert egl_clip.shape == osm_clip.shape == (12, 120, 160, 3)  # both clips decode, every frame
    assert np.abs(egl_clip.astype(int) - osm_clip).mean() <= 1.0
    assert egl.std() > 10  # a picture, not a blank frame: the cubes, table and caption are there


@pytest.mark.slow
def test_egl_draws_shadows(tmp_path):
    flat, _ = draw(tmp_path, "egl")
    shaded, _ = draw(tmp_path, "egl", shadows=True)
    darker = (flat.astype(int) - shaded).mean(axis=-1) > 10
    assert darker.mean() > 0.002  # the cubes cast shadows on the table


def test_a_ray_task_granted_a_gpu_draws_with_egl(monkeypatch):
    monkeypatch.setenv("MUJOCO_GL", "osmesa")
    assert gl_env(1) == {"MUJOCO_GL": "egl", "PYOPENGL_PLATFORM": "egl"}
    assert gl_env(0.5)["MUJOCO_GL"] == "egl"
    assert gl_env(0) == {"MUJOCO_GL": "osmesa", "PYOPENGL_PLATFORM": "osmesa"}  # the driver's choice
    monkeypatch.setenv("MUJOCO_GL", "egl")  # software EGL chosen by the user holds without a GPU too
    assert gl_env(0)["MUJOCO_GL"] == "egl"
    monkeypatch.setenv("MUJOCO_GL", "glfw")  # a worker has no display
    assert gl_env(0)["MUJOCO_GL"] == "osmesa"
