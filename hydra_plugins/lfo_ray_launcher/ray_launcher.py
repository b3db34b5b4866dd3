"""The ``ray`` option of Hydra's ``hydra/launcher`` group, registered when Hydra scans its plugins."""

from dataclasses import dataclass
from typing import Sequence

from hydra.core.config_store import ConfigStore
from hydra.plugins.launcher import Launcher


@dataclass
class RayLauncherConf:
    """Nothing to set here: the jobs read the ``ray`` section of lfo.train's own config."""

    _target_: str = "hydra_plugins.lfo_ray_launcher.ray_launcher.RayLauncher"


ConfigStore.instance().store(group="hydra/launcher", name="ray", node=RayLauncherConf, provider="lfo")


class RayLauncher(Launcher):
    """Each job of the sweep a Ray task (:func:`lfo.pipeline.cluster.sweep.launch`)."""

    def __init__(self) -> None:
        self.hydra_context = self.task_function = self.config = None

    def setup(self, *, hydra_context, task_function, config) -> None:
        self.hydra_context, self.task_function, self.config = hydra_context, task_function, config

    def launch(self, job_overrides: Sequence[Sequence[str]], initial_job_idx: int):
        from lfo.pipeline.cluster.sweep import launch

        return launch(self.hydra_context, self.task_function, self.config, job_overrides, initial_job_idx)
