"""The schema of ``python -m lfo.train``, apart from the other commands' (:mod:`lfo.pipeline.config`).

Its sections are the stages' own configs, whose modules import torch, scipy and the models; kept
here, the other commands compose without loading them, so a bad input is refused in a fraction
of the time and memory (docs/limits.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

from omegaconf import MISSING

from lfo.models.config import ModelConfig
from lfo.pipeline.cluster.session import RayConfig
from lfo.pipeline.config import AgentConfig, TaskConfig
from lfo.pipeline.stages.agents import AgentsStageConfig
from lfo.pipeline.stages.events import EventsConfig
from lfo.pipeline.stages.models import GeneralisationConfig


@dataclass
class TrainConfig:
    """``python -m lfo.train``."""

    pipeline: str = "actions"  # actions (capture -> models -> agents for task=<action>) | events (the slot model)
    task: Optional[TaskConfig] = None  # the action (required by the actions pipeline)
    model: ModelConfig = field(default_factory=ModelConfig)
    agent: AgentConfig = MISSING  # the default agent, whose score is the headline (tasks/agent/)
    agents: AgentsStageConfig = field(default_factory=AgentsStageConfig)  # the agents stage
    #: the sets beyond the held-out split the models are measured on (cross-session, -recording, -style)
    generalisation: GeneralisationConfig = field(default_factory=GeneralisationConfig)
    events: EventsConfig = field(default_factory=EventsConfig)  # the events pipeline (tasks/events/)
    #: null = the embedded synthetic default set; rendered = its MuJoCo RGB-D version; or ECAT sessions
    data: Optional[str] = None
    #: the classifier's and, where model.features leaves it null, the progress models' set (lfo.features.FEATURE_SETS:
    #: qual | quant | both | qual_rel | qual_inv | qual_reld | qual_reld_orient | qual_start | qual_start_rel;
    #: docs/features.md); qual_reld_orient: the classifier's best on the 15-class recordings (docs/models.md)
    features: str = "qual_reld_orient"
    seed: int = 0
    threads: int = 1  # torch CPU threads (0 = torch's default); small nets run fastest on one
    stage: str = "all"  # models | agents | all
    artifacts: Optional[str] = None  # default artifacts/<task>/
    #: with `-m ... hydra/launcher=ray`: the cluster (ray.address; null = a local Ray for the run) and each job's
    #: resources; the events CV runs its folds on it when ray.address is set
    ray: RayConfig = field(default_factory=RayConfig)
