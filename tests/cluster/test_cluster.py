"""Sweeps, batch rendering and performing, CV folds and faults on a real two-node Ray cluster.

Every result is compared with the serial run's: the same models byte for byte, the same metrics
but for the seconds they took, the same clips byte for byte, the same trajectories.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow

TINY = ["model.training.max_epochs=2", "model.training.batches_per_epoch=2", "model.augmentation.rigid=0",
        "model.training.max_seconds=20"]
SWEEP = ["-m", "task=closer,away", "data=data", "stage=models", *TINY]
JOBS = ("closer-seed0", "away-seed0")
CLIPS = ["task=closer", "n=4", "reward=rules", "agent=greedy_continuous", "time_budget=null", "width=160",
         "height=120"]


def lfo(args: list[str], cwd: Path, env: dict | None = None, timeout: int = 600) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", *args], cwd=cwd, capture_output=True, text=True, timeout=timeout,
                          env={**os.environ, **(env or {})})


def workdir(tmp_path: Path, name: str, data: Path) -> Path:
    d = tmp_path / name
    d.mkdir()
    (d / "data").symlink_to(data)
    return d


def timeless(obj):
    """``obj`` without what measures time or place (seconds, where a Ray job ran)."""
    if isinstance(obj, dict):
        return {k: timeless(v) for k, v in obj.items() if "seconds" not in k and k != "ray"}
    if isinstance(obj, list):
        return [timeless(v) for v in obj]
    return obj


def job_figures(root: Path, job: str) -> tuple:
    folder = root / "artifacts" / "multirun" / job
    metrics = timeless(json.loads((folder / "metrics.json").read_text()))
    return metrics, (folder / "progress" / "model.pt").read_bytes(), (folder / "classifier" / "model.pt").read_bytes()


@pytest.fixture(scope="module")
def serial_sweep(tmp_path_factory, sweep_data) -> Path:
    root = workdir(tmp_path_factory.mktemp("serial"), "serial", sweep_data)
    r = lfo(["lfo.train", *SWEEP], root)
    assert r.returncode == 0, r.stderr[-2000:]
    return root


def test_sweep_runs_a_job_on_each_node_and_equals_the_serial_sweep(ray_cluster, serial_sweep, sweep_data, tmp_path):
    root = workdir(tmp_path, "ray", sweep_data)
    r = lfo(["lfo.train", *SWEEP, "hydra/launcher=ray", f"ray.address={ray_cluster}"], root)
    assert r.returncode == 0, r.stderr[-3000:]
    nodes = set()
    for job in JOBS:
        assert job_figures(root, job) == job_figures(serial_sweep, job), job
        summary = json.loads((root / "artifacts" / "multirun" / job / "summary.json").read_text())
        assert summary["ray"]["address"].endswith(":" + ray_cluster.split(":")[1])
        nodes.add(summary["ray"]["node_id"])
        assert summary["artifacts"] == f"artifacts/multirun/{job}"
    assert len(nodes) == 2  # one CPU per node, one CPU per job: both nodes worked
    assert not list((root / "artifacts" / "multirun").glob(".*"))  # no staging folder left


def test_a_sweep_without_an_address_runs_on_a_local_ray_of_its_own(ray_cluster, serial_sweep, sweep_data, tmp_path):
    """No ``ray.address``: a local Ray is started for the run (even with a cluster on this
    machine), its imports going on while Ray starts; the job equals the serial one."""
    root = workdir(tmp_path, "local", sweep_data)
    r = lfo(["lfo.train", "-m", "task=closer", *SWEEP[2:], "hydra/launcher=ray"], root)
    assert r.returncode == 0, r.stderr[-3000:]
    assert job_figures(root, "closer-seed0") == job_figures(serial_sweep, "closer-seed0")
    summary = json.loads((root / "artifacts" / "multirun" / "closer-seed0" / "summary.json").read_text())
    assert summary["ray"]["address"] and not summary["ray"]["address"].endswith(":" + ray_cluster.split(":")[1])


def _sweep_workers() -> list[int]:
    """Pids of the Ray workers now running a sweep job (Ray titles a busy worker ``ray::<task>``)."""
    found = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            if b"ray::sweep_job" in Path(f"/proc/{pid}/cmdline").read_bytes():
                found.append(int(pid))
        except OSError:
            pass
    return found


def _as_in_a_terminal() -> None:
    """Ctrl-C's default action, as a terminal gives it (a shell's background job, as CI may run
    the tests in, starts with SIGINT ignored, and Python then never raises KeyboardInterrupt)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start_sweep(root: Path, ray_cluster: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "lfo.train", *SWEEP, "hydra/launcher=ray",
                             f"ray.address={ray_cluster}"], cwd=root, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, preexec_fn=_as_in_a_terminal)


def _wait_for_workers(proc: subprocess.Popen, root: Path, timeout: float = 120) -> list[int]:
    """The workers running this sweep's jobs, once one of its jobs is writing its staging folder
    (a worker of an earlier test may still carry the title for a moment)."""
    multirun = root / "artifacts" / "multirun"
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout and proc.poll() is None:
        running = _sweep_workers()
        if running and multirun.is_dir() and any(p.name.endswith(".partial") for p in multirun.iterdir()):
            return running
        time.sleep(0.05)
    raise AssertionError(f"no sweep job started on the cluster (status {proc.poll()})")


def test_a_killed_worker_is_retried_and_the_sweep_ends_as_the_serial_one(ray_cluster, serial_sweep, sweep_data,
                                                                          tmp_path):
    root = workdir(tmp_path, "killed", sweep_data)
    proc = _start_sweep(root, ray_cluster)
    for pid in _wait_for_workers(proc, root):  # every job running now dies mid-way
        os.kill(pid, signal.SIGKILL)
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err[-3000:]
    for job in JOBS:
        assert job_figures(root, job) == job_figures(serial_sweep, job), job
    assert not list((root / "artifacts" / "multirun").glob(".*"))


def test_ctrl_c_cancels_the_jobs_and_leaves_no_half_written_folder(ray_cluster, sweep_data, tmp_path):
    root = workdir(tmp_path, "interrupted", sweep_data)
    proc = _start_sweep(root, ray_cluster)
    _wait_for_workers(proc, root)  # a job is writing its staging folder
    proc.send_signal(signal.SIGINT)
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err[-3000:]
    assert "interrupted" in err
    multirun = root / "artifacts" / "multirun"
    left = sorted(p.name for p in multirun.iterdir()) if multirun.is_dir() else []
    assert not [n for n in left if n.startswith(".")], left  # no staging folder
    assert all((multirun / n / "summary.json").is_file() for n in left), left  # any folder there is whole
    t0 = time.monotonic()
    while _sweep_workers() and time.monotonic() - t0 < 30:
        time.sleep(0.2)
    assert not _sweep_workers()  # the cancelled jobs' workers were stopped


def _clips(folder: Path) -> tuple[list, dict]:
    manifest = json.loads((folder / "manifest.json").read_text())
    entries = [timeless({k: v for k, v in c.items() if k != "folder"}) for c in manifest["clips"]]
    return entries, {c["file"]: (folder / c["file"]).read_bytes() for c in manifest["clips"]}


@pytest.mark.parametrize("gl, ask", [("osmesa", []), ("egl", ["ray.num_gpus=1"])])
def test_four_clip_render_across_the_cluster_equals_the_serial_render(ray_cluster, tmp_path, gl, ask):
    serial = lfo(["lfo.render", *CLIPS, "out=serial"], tmp_path, env={"MUJOCO_GL": gl})
    assert serial.returncode == 0, serial.stderr[-2000:]
    r = lfo(["lfo.render", *CLIPS, "out=ray", "engine=ray", f"ray.address={ray_cluster}", *ask], tmp_path,
            env={"MUJOCO_GL": "osmesa"})  # the driver's own choice; a task granted a GPU takes EGL
    assert r.returncode == 0, r.stderr[-3000:]
    assert f"GL: {gl}" in r.stdout
    entries, files = _clips(tmp_path / "ray")
    assert len(entries) == 4 and (entries, files) == _clips(tmp_path / "serial")


def test_perform_in_physics_across_the_cluster_equals_the_serial_run(ray_cluster, tmp_path):
    args = ["lfo.perform", "task=past", "n=4", "reward=rules", "agent=lookahead_continuous", "time_budget=null",
            "sim=3d", "seed=2"]
    assert lfo([*args, "out=serial"], tmp_path).returncode == 0
    r = lfo([*args, "out=ray", "engine=ray", "workers=2", f"ray.address={ray_cluster}"], tmp_path)
    assert r.returncode == 0, r.stderr[-3000:]
    runs = [timeless(json.loads((tmp_path / d / "trajectories.json").read_text())) for d in ("serial", "ray")]
    assert len(runs[1]) == 4 and runs[0] == runs[1]


def test_events_folds_run_as_ray_tasks_with_the_figures_of_forked_workers(ray_cluster, tmp_path):
    from lfo.pipeline.cluster.session import RayConfig
    from lfo.pipeline.stages.events import run_events_stage
    from tests.helpers.events_synth import synthetic_file

    data = tmp_path / "recordings"
    data.mkdir()
    synthetic_file(data / "pushto.xml", "To", 8, seed=1)
    synthetic_file(data / "pushfrom.xml", "From", 8, seed=2)
    tiny = {"hidden": 16, "epochs": 3, "batch": 32, "lr": 0.005, "context": 5, "steps": 12, "session_steps": 8}
    cfg = {"folds": 2, "split_seeds": 1, "feature_sets": ["quant"], "decoders": ["crf", "independent"],
           "hparams": tiny, "progress": False}
    forked = run_events_stage(data, {**cfg, "workers": 2}, tmp_path / "forked", seed=3)
    import ray

    try:  # this test process joins the cluster as a driver, and leaves it after
        on_ray = run_events_stage(data, cfg, tmp_path / "ray", seed=3, ray_config=RayConfig(address=ray_cluster))
    finally:
        ray.shutdown()
    runs = [json.loads((tmp_path / d / "metrics.json").read_text())["configs"] for d in ("forked", "ray")]
    assert runs[0] == runs[1] and forked["whole"] == on_ray["whole"]
