"""Hydra's ConfigStore filled with the commands' schemas, each command taking only what it needs.

The schemas are in :mod:`lfo.pipeline.config` and (for ``lfo.train``, whose sections import the
stages and so torch) :mod:`lfo.pipeline.train_schema`; registering per command keeps the light
commands light (docs/limits.md).
"""

from __future__ import annotations

from typing import Sequence

#: The modules :func:`register` imports for ``lfo.train`` (torch among them: seconds of a run).
TRAIN_MODULES = ("lfo.pipeline.train_schema", "lfo.pipeline.stages.events", "lfo.agents", "lfo.pipeline.train")


def chosen_agents(config_name: str, overrides: Sequence[str]) -> list[str]:
    """The agents a compose of ``config_name`` with ``overrides`` can select: those named by
    ``agent=`` (a sweep's list too), else the default of ``tasks/<config_name>.yaml``."""
    from omegaconf import OmegaConf

    from lfo.utils.cli import CONFIG_DIR

    named = [v for o in overrides if o.lstrip("+~").startswith("agent=") for v in o.split("=", 1)[1].split(",")]
    if named:
        return [v.strip() for v in named if v.strip()]
    defaults = OmegaConf.to_container(OmegaConf.load(CONFIG_DIR / f"{config_name}.yaml")).get("defaults") or []
    return [str(d["agent"]) for d in defaults if isinstance(d, dict) and "agent" in d]


def register(config_name: str | None = None, overrides: Sequence[str] | None = None) -> None:
    """Store the schemas in Hydra's ConfigStore (idempotent; called before any config is composed).

    With ``config_name``, only what that command's config needs: the train schema (the stages,
    the models) only for ``lfo.train``, the model group for ``lfo.train`` and ``lfo.tune``; with
    ``overrides`` too, only the agents it can select (:func:`chosen_agents`; a policy-gradient
    agent's schema imports torch). ``None`` stores everything.
    """
    from hydra.core.config_store import ConfigStore

    from lfo.pipeline.config import AGENT_COMMANDS, COMMANDS, AgentConfig, TaskConfig

    cs = ConfigStore.instance()
    for name, schema in COMMANDS.items():
        if config_name in (None, name):
            cs.store(name=f"{name}_schema", node=schema)
    if config_name in (None, "train"):
        from lfo.pipeline.train_schema import TrainConfig  # the stages' configs: torch, scipy, the models

        cs.store(name="train_schema", node=TrainConfig)
        from lfo.pipeline.stages.events import EventsConfig

        cs.store(group="events", name="cv_schema", node=EventsConfig)
    if config_name in (None, "train", "tune"):  # the model group (tasks/model/); lfo.models.config is light
        from lfo.models.config import ModelConfig

        cs.store(group="model", name="lstm_schema", node=ModelConfig)
    cs.store(group="task", name="task_schema", node=TaskConfig)
    if config_name is None or config_name in AGENT_COMMANDS:
        from lfo import agents

        wanted = agents.names() if config_name is None or overrides is None else [
            n for n in chosen_agents(config_name, overrides) if n in agents.names()]
        for name in wanted:
            cs.store(group="agent", name=f"{name}_schema", node=AgentConfig(name=name, params=agents.params_schema(name)()))
