"""Choose the OpenGL backend (``MUJOCO_GL``) before MuJoCo or dm_control is imported.

MuJoCo and dm_control read ``MUJOCO_GL`` once, at import. Headless machines need ``egl`` (a GPU)
or ``osmesa`` (software, CPU only); left unset, dm_control tries GLFW and warns about a missing
X display. :func:`select_gl` keeps a user's valid choice, refuses an unknown one, and otherwise
picks EGL where an NVIDIA device or an EGL vendor library for one is present, else OSMesa.
Every sim3d module imports this module first.
"""

from __future__ import annotations

import glob
import os

from lfo.utils.errors import InputError

#: Backends MuJoCo's Python bindings accept.
BACKENDS: tuple[str, ...] = ("egl", "osmesa", "glfw")


def gpu_present() -> bool:
    """True if this machine shows an NVIDIA device node or a DRM render node with EGL."""
    if glob.glob("/dev/nvidia[0-9]*"):
        return True
    return bool(glob.glob("/dev/dri/renderD*")) and bool(
        glob.glob("/usr/share/glvnd/egl_vendor.d/*nvidia*") or os.environ.get("LFO_FORCE_EGL"))


def select_gl(environ: dict | None = None) -> str:
    """Set ``MUJOCO_GL`` (and ``PYOPENGL_PLATFORM``) in ``environ``; return the backend.

    Args:
        environ: the environment to read and edit (default ``os.environ``).

    Raises:
        InputError: ``MUJOCO_GL`` is set to a value MuJoCo does not know.
    """
    env = os.environ if environ is None else environ
    chosen = env.get("MUJOCO_GL", "").strip().lower()
    if chosen:
        if chosen not in BACKENDS:
            raise InputError(f"MUJOCO_GL={env['MUJOCO_GL']!r} is not a known backend; expected one of "
                             f"{', '.join(BACKENDS)} (or unset it to choose automatically)")
    else:
        chosen = "egl" if gpu_present() else "osmesa"
    env["MUJOCO_GL"] = chosen
    if chosen in ("egl", "osmesa"):  # PyOpenGL must load the same platform (an inherited other one fails)
        env["PYOPENGL_PLATFORM"] = chosen
    return chosen


BACKEND: str = select_gl()
