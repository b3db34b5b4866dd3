"""MUJOCO_GL: a user's valid choice is kept, an unknown one is refused, unset picks by hardware."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from lfo.sim3d.gl import gpu_present, select_gl
from lfo.utils.errors import InputError

REPO = Path(__file__).resolve().parents[2]


def test_user_choice_kept():
    env = {"MUJOCO_GL": "EGL"}
    assert select_gl(env) == "egl"
    assert env["MUJOCO_GL"] == "egl" and env["PYOPENGL_PLATFORM"] == "egl"


def test_an_inherited_other_pyopengl_platform_follows_the_choice():
    # a test or Ray driver that chose osmesa passes PYOPENGL_PLATFORM=osmesa on to a process that
    # asks for EGL: PyOpenGL would refuse EGL ("should be either unset or 'egl'")
    env = {"MUJOCO_GL": "egl", "PYOPENGL_PLATFORM": "osmesa"}
    assert select_gl(env) == "egl" and env["PYOPENGL_PLATFORM"] == "egl"


def _listed(folder: str) -> list[str]:
    return os.listdir(folder) if os.path.isdir(folder) else []


def test_unset_picks_by_hardware(monkeypatch):
    """The documented rule, read off this machine's /dev by the test itself: EGL with an NVIDIA device
    node, or a render node with NVIDIA's EGL vendor file; OSMesa otherwise."""
    monkeypatch.delenv("LFO_FORCE_EGL", raising=False)
    nvidia = any(re.fullmatch(r"nvidia\d+", n) for n in _listed("/dev"))
    render = any(n.startswith("renderD") for n in _listed("/dev/dri"))
    vendor = any("nvidia" in n for n in _listed("/usr/share/glvnd/egl_vendor.d"))
    expected = "egl" if nvidia or (render and vendor) else "osmesa"
    env: dict[str, str] = {}
    assert select_gl(env) == expected and gpu_present() == (expected == "egl")
    assert env["MUJOCO_GL"] == expected


def test_unknown_value_refused():
    with pytest.raises(InputError, match="MUJOCO_GL='vulkan' is not a known backend"):
        select_gl({"MUJOCO_GL": "vulkan"})


def test_unknown_value_is_one_line_exit_2_from_a_command():
    env = {**os.environ, "MUJOCO_GL": "vulkan"}
    proc = subprocess.run([sys.executable, "-m", "lfo.replay", "path=nowhere", "annotation=a1", "out=x.mp4"],
                          cwd=REPO, env=env, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "MUJOCO_GL" in lines[0], proc.stderr
