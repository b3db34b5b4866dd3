"""MUJOCO_GL: a user's valid choice is kept, an unknown one is refused, unset picks by hardware."""

from __future__ import annotations

import os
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


def test_unset_picks_by_hardware():
    env: dict[str, str] = {}
    assert select_gl(env) == ("egl" if gpu_present() else "osmesa")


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
