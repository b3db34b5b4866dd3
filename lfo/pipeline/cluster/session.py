"""Join a Ray cluster, or start a local one for the run, and say where a task is running.

``address`` is ``HOST:PORT`` of a cluster started with ``ray start --head`` (``auto`` finds the one
on this machine); ``None`` starts a local Ray with this machine's CPUs and stops it at exit. Each
task's OpenGL backend is chosen by :func:`gl_env`: EGL on a worker granted a GPU, else the
driver's choice (OSMesa or Mesa's software EGL), so no GL context is ever pickled.
"""

from __future__ import annotations

import logging
import os
from dataclasses import dataclass
from typing import Callable, Optional, Sequence, TypeVar

from lfo.utils.errors import InputError

T = TypeVar("T")


@dataclass
class RayConfig:
    """The ``ray`` section of ``lfo.train``, ``lfo.perform`` and ``lfo.render``."""

    address: Optional[str] = None  # HOST:PORT of a running cluster (ray start --head); null = a local Ray for the run
    num_cpus: float = 1.0  # CPUs each job or batch task asks for
    num_gpus: float = 0.0  # GPUs each task asks for (EGL rendering on GPU nodes)
    max_retries: int = 2  # times a task whose worker or node died is run again

    @classmethod
    def of(cls, cfg) -> "RayConfig":
        """The ``ray`` section of a composed command config (the defaults if it has none)."""
        from omegaconf import OmegaConf

        section = cfg.get("ray") if hasattr(cfg, "get") else None
        return cls(**OmegaConf.to_container(section, resolve=True)) if section is not None else cls()


#: Where the Ray job now running in this process runs (set by the task wrappers, read by lfo.train).
_PLACE: dict | None = None


def connect(address: str | None = None) -> dict:
    """``ray.init`` once per process; return the cluster's address and its CPU and GPU counts.

    Raises:
        InputError: no cluster answers at ``address``.
    """
    import ray

    if not ray.is_initialized():
        kwargs = dict(include_dashboard=False, logging_level=logging.WARNING, log_to_driver=True)
        if address:
            _reachable(address)
            kwargs["address"] = address
        else:  # "local": a Ray of its own, even where a `ray start` cluster runs on this machine
            kwargs.update(address="local", num_cpus=os.cpu_count() or 1)
        try:
            ray.init(**kwargs)
        except (ConnectionError, RuntimeError, ValueError) as exc:
            raise _no_cluster(address, str(exc).splitlines()[0]) from None
    res = ray.cluster_resources()
    return {"address": ray.get_runtime_context().gcs_address, "cpus": int(res.get("CPU", 0)),
            "gpus": int(res.get("GPU", 0)), "nodes": sum(1 for n in ray.nodes() if n.get("Alive"))}


def import_while(wait: Callable[[], T], modules: Sequence[str]) -> T:
    """``wait()``, with ``modules`` imported in a thread meanwhile.

    Ray's start is mostly waiting on its own processes, and the command's own imports (torch,
    the stages) are seconds of the same run. A module that fails to import in the thread is left
    to the caller's own import of it, which then fails where it would have.
    """
    import importlib
    import threading

    def load():
        for name in modules:
            try:
                importlib.import_module(name)
            except BaseException:  # noqa: BLE001 - re-raised by the caller's own import
                return

    thread = threading.Thread(target=load, name="lfo-imports", daemon=True)
    thread.start()
    try:
        return wait()
    finally:
        thread.join()


def check_address(address: str | None) -> None:
    """Refuse at once an ``address`` where nothing listens (None, a local Ray, passes)."""
    if address:
        _reachable(address)


def _reachable(address: str, timeout: float = 5.0) -> None:
    """Refuse at once a ``HOST:PORT`` where nothing listens (``ray.init`` would retry for minutes)."""
    import socket

    if address == "auto":
        return
    host, _, port = address.rpartition(":")
    if not host or not port.isdigit():
        raise InputError(f"ray.address={address}: expected HOST:PORT (the head's, from `ray start --head`) or auto")
    try:
        socket.create_connection((host, int(port)), timeout=timeout).close()
    except OSError as exc:
        raise _no_cluster(address, exc.strerror or str(exc)) from None


def _no_cluster(address: str, why: str) -> InputError:
    return InputError(f"ray.address={address}: no Ray cluster answers there ({why}); start one with "
                      "`ray start --head` or leave ray.address unset")


def here() -> dict:
    """This task's cluster address and node id (called inside a Ray task)."""
    import ray

    ctx = ray.get_runtime_context()
    return {"address": ctx.gcs_address, "node_id": ctx.get_node_id()}


def set_place(place: dict | None) -> None:
    """Record (or clear, with None) where the job now running in this process runs."""
    global _PLACE
    _PLACE = place


def place() -> dict | None:
    """Where the job now running in this process runs on Ray (None outside a Ray job)."""
    return _PLACE


def gl_env(num_gpus: float) -> dict:
    """The GL environment for a task: EGL with a GPU, else the driver's own choice (never GLFW)."""
    from lfo.sim3d.gl import select_gl

    if num_gpus > 0:
        return {"MUJOCO_GL": "egl", "PYOPENGL_PLATFORM": "egl"}
    env = {k: os.environ[k] for k in ("MUJOCO_GL",) if k in os.environ}
    backend = select_gl(env)
    backend = "osmesa" if backend == "glfw" else backend
    return {"MUJOCO_GL": backend, "PYOPENGL_PLATFORM": backend}


def task_options(cfg: RayConfig | None, *, gl: bool = False) -> dict:
    """``.options(...)`` for a Ray task: its resources, retries, and (rendering) its GL backend."""
    cfg = cfg or RayConfig()
    if cfg.num_cpus <= 0 or cfg.num_gpus < 0 or cfg.max_retries < 0:
        raise InputError(f"ray.num_cpus={cfg.num_cpus} ray.num_gpus={cfg.num_gpus} ray.max_retries={cfg.max_retries}: "
                         "expected num_cpus > 0, num_gpus >= 0, max_retries >= 0")
    opts = {"num_cpus": float(cfg.num_cpus), "num_gpus": float(cfg.num_gpus), "max_retries": int(cfg.max_retries),
            "retry_exceptions": False}
    if gl:
        opts["runtime_env"] = {"env_vars": gl_env(cfg.num_gpus)}
    return opts
