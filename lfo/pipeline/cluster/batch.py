"""``lfo.perform ... engine=ray`` and ``lfo.render ... engine=ray``: layouts and clips split across Ray workers.

The layouts are cut into ``workers`` contiguous parts (0: one per CPU of the cluster), each part
a Ray task that gets the progress model from the object store. A search agent's layout ``i``
draws from a random stream of its own (:func:`lfo.pipeline.perform.perform_layouts`), so the
parts perform as the whole batch does: the trajectories equal a serial run's. A policy agent in
2-D acts on every layout at once in one vector env (3.5 ms a move), whose random draws after a
refused move depend on the batch, so it runs as one task; closed-loop in 3-D each layout is its
own episode and they are split. Each render task makes its MuJoCo scene and GL context in its own
worker (EGL when it was granted a GPU, :func:`.session.gl_env`) and sends the MP4s back, so the
workers need no shared filesystem; the driver writes them (atomically) and rewrites the manifest
as each part arrives, as a serial run does after each clip.
"""

from __future__ import annotations

import dataclasses
import tempfile
from pathlib import Path

from lfo.pipeline.cluster.session import RayConfig, connect, task_options
from lfo.pipeline.cluster.tasks import run_tasks
from lfo.utils.errors import InputError


def parts(n: int, workers: int, cpus: int) -> list[range]:
    """``n`` items in ``workers`` (0: ``cpus``) contiguous, nearly equal ranges; none empty."""
    if workers < 0:
        raise InputError(f"workers={workers}: expected 0 (one per CPU of the cluster) or more")
    k = max(1, min(n, workers or cpus or 1))
    edges = [round(j * n / k) for j in range(k + 1)]
    return [range(a, b) for a, b in zip(edges, edges[1:]) if b > a]


def _perform_part(action, agent_name, params, layouts, table, model, seed, first, time_budget, speed,
                  policy: bytes | None, physics: bool, execute: bool) -> list:
    """One part of a batch in a Ray worker: perform (and with ``execute``, slide in physics)."""
    from lfo.pipeline.perform import execute_in_physics, perform_layouts

    with tempfile.TemporaryDirectory(prefix="lfo-policy-") as tmp:
        policies = None
        if policy is not None:
            policies = Path(tmp)
            (policies / f"{agent_name}.pt").write_bytes(policy)
        demos = perform_layouts(action, agent_name, params, layouts, table, model, seed, time_budget, speed,
                                policies, progress_bar=False, physics=physics, first=first)
    return execute_in_physics(demos, table, progress_bar=False) if execute else demos


def perform_on_ray(action: str, agent_name: str, params: dict, layouts: list, table, model, *, seed: int,
                   time_budget, speed, policies: Path | None, physics: bool, execute: bool,
                   ray_config: RayConfig, workers: int = 0) -> list:
    """:func:`lfo.pipeline.perform.perform_layouts` (+ ``execute_in_physics``) split across Ray workers."""
    import ray

    from lfo import agents
    from lfo.pipeline.perform import policy_file

    learns = agents.agent_class(agent_name)[0].learns
    policy = policy_file(policies, agent_name).read_bytes() if learns else None
    cluster = connect(ray_config.address)
    ranges = [range(len(layouts))] if learns and not physics else parts(len(layouts), workers, cluster["cpus"])
    model_ref = ray.put(model)
    calls = [(action, agent_name, params, [layouts[i] for i in r], table, model_ref, seed, r.start, time_budget,
              speed, policy, physics, execute) for r in ranges]
    results = run_tasks(_perform_part, calls, task_options(ray_config, gl=physics or execute),
                        desc=f"perform {action} on Ray")
    return [d for part in results for d in part]


def _render_part(action, demos, first, model, version, view, inset, sim, width, height, captions) -> tuple:
    """Render one part in a Ray worker (its own scene and GL context): its GL backend and (clip, MP4 bytes) pairs."""
    from lfo.pipeline.render import render_batch
    from lfo.sim3d.gl import BACKEND

    with tempfile.TemporaryDirectory(prefix="lfo-clips-") as tmp:
        clips = render_batch(action, Path(tmp), demos, model, version, view, inset, sim, width, height,
                             progress_bar=False, captions=captions, first=first)
        return BACKEND, [(c, (Path(tmp) / c.file).read_bytes()) for c in clips]


def render_on_ray(action: str, out: Path, demos: list, model, version: str, view: str, inset: bool, sim: str,
                  width: int, height: int, *, captions: bool, ray_config: RayConfig, workers: int = 0) -> tuple:
    """:func:`lfo.pipeline.render.render_batch` split across Ray workers: the clips in layout order
    and the GL backends the workers drew with."""
    import ray

    from lfo.core.clips import write_manifest
    from lfo.utils.atomic import write_bytes

    out.mkdir(parents=True, exist_ok=True)
    cluster = connect(ray_config.address)
    ranges = parts(len(demos), workers, cluster["cpus"])
    model_ref = ray.put(model)
    calls = [(action, [demos[i] for i in r], r.start, model_ref, version, view, inset, sim, width, height, captions)
             for r in ranges]
    done: dict[int, list] = {}
    backends: set[str] = set()

    def arrived(i: int, result: tuple) -> None:
        backend, part = result
        backends.add(backend)
        clips = []
        for clip, data in part:
            write_bytes(out / clip.file, data)
            clips.append(dataclasses.replace(clip, folder=str(out)))
        done[i] = clips
        write_manifest(out, [c for j in sorted(done) for c in done[j]])

    run_tasks(_render_part, calls, task_options(ray_config, gl=True), desc=f"render {action} on Ray",
              on_result=arrived)
    if not demos:
        write_manifest(out, [])
    return [c for j in sorted(done) for c in done[j]], sorted(backends)
