"""Hydra sweep jobs as Ray tasks: what ``hydra/launcher=ray`` runs (``hydra_plugins.lfo_ray_launcher``).

Each job composes its config on the driver, then runs ``lfo.train``'s task function in a Ray
worker, in the directory the command ran from (a cluster's nodes need it on a shared
filesystem), so its artifacts land where a serial run puts them. The job's folder is staged
and renamed into place when it ends (:func:`lfo.pipeline.artifacts.staged`): a job retried after
its worker died, or cancelled by Ctrl-C, leaves no half-written folder. ``summary.json`` records
where the job ran (``"ray": {"address", "node_id"}``).
"""

from __future__ import annotations

import contextlib
import io
import logging
import os
import sys
from pathlib import Path
from typing import Sequence

from lfo.pipeline.cluster.session import RayConfig, connect, here, set_place, task_options
from lfo.pipeline.cluster.tasks import run_tasks
from lfo.utils.errors import InputError

log = logging.getLogger(__name__)


class _Tee(io.TextIOBase):
    """stderr that is also kept, so a job's one-line ``error:`` reaches the driver."""

    def __init__(self, stream):
        self.stream, self.kept = stream, io.StringIO()

    def write(self, s):
        self.kept.write(s)
        return self.stream.write(s)

    def flush(self):
        self.stream.flush()


def start_ray(overrides: Sequence[str]) -> dict:
    """Join the sweep's cluster (``ray.address=`` of ``overrides``) or start a local Ray, before
    any config is composed: an address where nothing listens is refused at once. While Ray
    starts, ``lfo.train``'s own imports (torch, the stages) go on in a thread."""
    from lfo.pipeline.cluster.session import check_address, import_while
    from lfo.pipeline.schemas import TRAIN_MODULES

    address = next((o.split("=", 1)[1] for o in overrides if o.startswith("ray.address=")), None)
    address = None if address in (None, "null") else address
    check_address(address)
    return import_while(lambda: connect(address), TRAIN_MODULES)


def sweep_job(hydra_context, sweep_config, task_function, singleton_state, cwd: str):
    """One sweep job in a Ray worker: ``("done", JobReturn)`` or ``("exit", code, error line)``."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.core.singleton import Singleton
    from hydra.core.utils import run_job, setup_globals

    if not Path(cwd).is_dir():
        raise InputError(f"node {here()['node_id'][:12]} has no folder {cwd}: run sweeps from a folder every node "
                         f"shares (docs/cluster.md)")
    os.chdir(cwd)
    os.environ["TQDM_DISABLE"] = "1"  # a worker's bars would reach the driver as pages of lines
    setup_globals()
    Singleton.set_state(singleton_state)
    HydraConfig.instance().set_config(sweep_config)
    set_place(here())
    tee = _Tee(sys.stderr)
    try:
        with contextlib.redirect_stderr(tee):
            ret = run_job(hydra_context=hydra_context, task_function=task_function, config=sweep_config,
                          job_dir_key="hydra.sweep.dir", job_subdir_key="hydra.sweep.subdir")
    except SystemExit as exc:
        errors = [ln for ln in tee.kept.getvalue().splitlines() if ln.startswith("error:")]
        return ("exit", exc.code, errors[-1] if errors else f"error: job exited with status {exc.code}")
    finally:
        set_place(None)
    return ("done", ret)


def launch(hydra_context, task_function, config, job_overrides: Sequence[Sequence[str]], initial_job_idx: int):
    """Run every job of the sweep as a Ray task; their ``JobReturn``s in job order.

    A job that exits with an error (a bad override: ``error: ...``, status 2) ends the sweep with
    that line and status once the other jobs are done, as a serial sweep would have.
    """
    from hydra.core.singleton import Singleton
    from hydra.core.utils import configure_log, filter_overrides, setup_globals
    from omegaconf import open_dict

    setup_globals()
    configure_log(config.hydra.hydra_logging, config.hydra.verbose)
    rcfg = RayConfig.of(config)
    cluster = connect(rcfg.address)
    print(f"ray: {len(job_overrides)} jobs on {cluster['address']} ({cluster['nodes']} nodes, {cluster['cpus']} CPUs)",
          file=sys.stderr)
    calls = []
    for idx, overrides in enumerate(job_overrides, start=initial_job_idx):
        log.info("\t#%d : %s", idx, " ".join(filter_overrides(overrides)))
        sweep_config = hydra_context.config_loader.load_sweep_config(config, list(overrides))
        with open_dict(sweep_config):
            sweep_config.hydra.job.id = f"ray_job_{idx}"
            sweep_config.hydra.job.num = idx
        calls.append((hydra_context, sweep_config, task_function, Singleton.get_state(), os.getcwd()))
    try:
        results = run_tasks(sweep_job, calls, task_options(rcfg), desc="sweep jobs")
    except BaseException:  # Ctrl-C: the cancelled jobs' workers were stopped mid-way; drop their staging
        for call in calls:
            _drop_staging(call[1])
        raise
    failed = [r for r in results if r[0] == "exit" and r[1] not in (0, None)]
    if failed:
        print(failed[0][2], file=sys.stderr)
        raise SystemExit(failed[0][1])
    return [r[1] for r in results]


def _drop_staging(sweep_config) -> None:
    """Remove a cancelled job's staging folder (:func:`lfo.pipeline.artifacts.staged`); its folder stays as it was."""
    import shutil

    from lfo.pipeline.artifacts import artifacts_dir, staging_dir
    from lfo.pipeline.train import check

    try:
        out = artifacts_dir(sweep_config.get("artifacts"), check(sweep_config), seed=sweep_config.seed, multirun=True)
    except InputError:
        return
    shutil.rmtree(staging_dir(out), ignore_errors=True)
