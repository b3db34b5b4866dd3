"""Every command's config schema: typed dataclasses Hydra composes ``tasks/*.yaml`` and overrides against.

One source of defaults (the dataclasses here and in the layers they configure:
:mod:`lfo.models.config`, the agents' own arguments); the yaml files under ``tasks/`` only choose
group options (``task``, ``model``, ``agent``, ``events``) and Hydra's run folders. The schema
refuses unknown keys (``model.hiden=3``, ``+key=value``) and wrong types (``n=abc``) when the
config is composed, before any work starts.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, List, Optional

from omegaconf import MISSING

from lfo.features.qsr import QSRParams
from lfo.models.config import ModelConfig
from lfo.pipeline.cluster.session import RayConfig


@dataclass
class TaskConfig:
    """One action to perform (``tasks/task/<name>.yaml``; ``toward`` and ``next`` are aliases)."""

    name: str = MISSING  # the artifacts folder's name: the canonical action
    action: str = MISSING  # the action (closer | away | next_to | past | around)


@dataclass
class AgentConfig:
    """An agent option (``tasks/agent/<name>.yaml``): its registered name and its arguments."""

    name: str = MISSING
    params: Any = field(default_factory=dict)  # typed per agent: the arguments of its class


@dataclass
class PerformConfig:
    """``python -m lfo.perform``."""

    task: TaskConfig = MISSING
    agent: AgentConfig = MISSING
    configs: Optional[str] = None  # an lfo.configs/1 file; null = n random layouts from seed
    out: str = MISSING  # output folder; DIR/trajectories.json is written
    n: int = 30  # random layouts when configs is null
    seed: int = 0
    threads: int = 1  # torch CPU threads (0 = torch's default)
    artifacts: Optional[str] = None  # default artifacts/<task>/ (its progress/ model is the reward)
    reward: str = "model"  # model = the learned progress function; rules = lfo.evaluate.rules.RuleProgress
    planner: Optional[str] = None  # alias of agent (formats.md spells it planner=...)
    sim: str = "2d"  # 2d, or 3d: plan in 2-D, then slide each step with the hand in MuJoCo
    time_budget: Optional[float] = 5.0  # seconds per demonstration
    speed: Optional[float] = None  # m/s; null = the model's measured speed
    version: Optional[str] = None  # the progress model version (v1, v2, ...; null = the newest)
    engine: str = "local"  # local = this process; ray = layouts split across Ray workers (docs/cluster.md)
    workers: int = 0  # with engine=ray: tasks to split into (0 = one per CPU of the cluster)
    ray: RayConfig = field(default_factory=RayConfig)  # the cluster (ray.address) and what each task asks for


@dataclass
class RenderConfig:
    """``python -m lfo.render``."""

    task: TaskConfig = MISSING
    agent: AgentConfig = MISSING
    out: str = MISSING  # the clips folder (created); out/manifest.json lists the clips
    n: int = 30  # random layouts when configs is null
    seed: int = 0
    configs: Optional[str] = None  # an lfo.configs/1 file instead of random layouts
    artifacts: Optional[str] = None  # default artifacts/<task>/ (its progress/ model is the reward and the score)
    reward: str = "model"  # model | rules
    planner: Optional[str] = None  # alias of agent
    sim: str = "3d"  # 3d = execute the plan in physics (to = the reached poses); 2d = as planned
    view: str = "3d"  # 3d = the Kinect's view; topdown = the table seen from above
    inset: bool = True  # top-down inset in the 3-D view
    caption: bool = True  # the sentence on the frames; caption=false for the "which sentence" experiment
    time_budget: Optional[float] = 5.0  # planning seconds per demonstration
    speed: Optional[float] = None  # m/s; null = the model's measured speed
    width: int = 640
    height: int = 480
    version: Optional[str] = None  # the progress model version (v1, v2, ...; null = the newest)
    engine: str = "local"  # local = this process; ray = layouts and clips split across Ray workers, each with its own renderer
    workers: int = 0  # with engine=ray: tasks to split into (0 = one per CPU of the cluster)
    ray: RayConfig = field(default_factory=RayConfig)  # the cluster (ray.address); ray.num_gpus > 0 renders with EGL


@dataclass
class ScoreConfig:
    """``python -m lfo.score``."""

    task: TaskConfig = MISSING  # the action to score
    trajectories: str = MISSING  # lfo.trajectory/1 list: captured frames or performed steps
    out: Optional[str] = None  # output file for lfo.scores/1; null = print it to stdout
    artifacts: Optional[str] = None  # folder holding progress/ (default artifacts/<action>/; newest v*/ wins)
    model: Optional[str] = None  # a progress model folder to use instead of <artifacts>/progress
    version: Optional[str] = None  # the progress model version (v1, v2, ...; null = the newest)


@dataclass
class ClassifyConfig:
    """``python -m lfo.classify``."""

    task: Optional[TaskConfig] = None  # read artifacts/<action>/classifier (default: the newest artifacts/*/classifier)
    trajectories: str = MISSING  # lfo.trajectory/1 list: captured frames or performed steps
    artifacts: Optional[str] = None  # folder holding classifier/ (overrides task)
    model: Optional[str] = None  # a classifier folder to use instead
    out: Optional[str] = None  # output JSON file; null = print to stdout


@dataclass
class QsrConfig:
    """``python -m lfo.qsr``."""

    trajectories: Optional[str] = None  # a lfo.trajectory/1 file (JSON list or one object); relative to your cwd
    out: Optional[str] = None  # null = print to stdout; else write the JSON list to this file (atomically)
    #: qualitative distance: label -> threshold in block sizes (d <= threshold)
    argd: dict[str, float] = field(default_factory=lambda: dict(QSRParams().argd))
    mos: float = QSRParams.mos  # moving-or-static threshold, metres per frame
    qtc: float = QSRParams.qtc  # QTC_C quantisation factor, metres per frame
    #: relative yaw mod 90 degrees: label -> upper bound in degrees (the last must be 45)
    orient: dict[str, float] = field(default_factory=lambda: dict(QSRParams().orient))
    touch: float = QSRParams.touch  # block sizes of gap or interpenetration that count as touching (rcc ec)


@dataclass
class CaptureConfig:
    """``python -m lfo.capture``."""

    path: str = MISSING  # a files.param, a session folder, or a folder searched recursively
    out: str = MISSING  # trajectories file to write (JSON list), written atomically
    margin: int = 15  # frames kept before and after each annotation span
    plot: Optional[str] = None  # folder for one top-down PNG per demonstration (null = no plots)
    markers: Optional[str] = None  # glyph prototypes; null = the nearest markers.json beside/above the sessions
    smooth: int = 3  # moving-average window in frames (0 = no smoothing)
    max_speed: float = 2.0  # m/s; faster single-frame jumps are rejected as flicker
    reroute: bool = True  # refill gaps during which a block went round the other one, hidden behind it
    clear: bool = True  # move unseen frames out of the other cube's footprint (a fill never runs through it)
    hold_next_take: bool = True  # after a span, hold the scene at the take's end once the mover rests and leaves
    quiet: bool = False  # no progress bar


@dataclass
class SynthConfig:
    """``python -m lfo.synth``."""

    out: Optional[str] = None  # folder to write <Action>/Session<k>/files.param (+ truth.json) into; required
    n: int = 20  # performances per action (sessions of at most 20)
    seed: int = 0
    mode: str = "geometric"  # geometric (camera model) | rendered (MuJoCo RGB-D through cv2.aruco)
    style: str = "shared"  # the performer: shared | short | long | fast | hesitant | curvy | hidden (lfo.synth.performer)
    overwrite: bool = False  # replace an existing synthetic set at out


@dataclass
class ReplayConfig:
    """``python -m lfo.replay``."""

    path: str = MISSING  # a session folder or its files.param (ECAT)
    annotation: str = MISSING  # the annotation id (e.g. a4); a failed lookup lists the session's ids
    out: str = MISSING  # the MP4 to write (H.264, 30 fps)
    topdown: bool = False  # put a top-down view beside the camera view
    margin: int = 15  # frames shown before and after the annotated span
    width: int = 640
    height: int = 480


@dataclass
class ReviewConfig:
    """``python -m lfo.review``."""

    clips: Optional[str] = None  # folder with manifest.json (lfo.clips/1) or the manifest; null = what the db holds
    db: str = "review.sqlite"  # the SQLite database (created and migrated on start; never wiped)
    host: str = "127.0.0.1"  # 0.0.0.0 to let raters on the lab network connect
    port: int = 8000
    per_rater: Optional[int] = None  # items per rater per experiment (null = every item)
    seed: int = 0  # seeds the per-rater queue shuffles
    log_level: str = "info"  # request log level (info logs every request)
    raters: Optional[str] = None  # file of rater names to invite (one per line, # comments): each new one gets an access code
    reissue: bool = False  # give the raters listed in raters= new codes (their old codes stop working)
    codes: Optional[str] = None  # also write the new codes and sign-in links to this CSV (mode 0600)
    serve: bool = True  # false: set up the database (clips, raters) and exit without serving
    token: Optional[str] = None  # the experimenter's token for the results (default $LFO_REVIEW_TOKEN, else a random one, printed)
    allowed_hosts: List[str] = field(default_factory=list)  # host names raters use besides 127.0.0.1/localhost (DNS-rebinding guard)
    body_timeout: float = 10.0  # seconds a client has to send a request body
    ratings: Optional[str] = None  # an lfo.ratings/1 file to import (its grades as named raters' answers; idempotent)


@dataclass
class FeedbackConfig:
    """``python -m lfo.feedback``."""

    task: TaskConfig = MISSING
    agent: AgentConfig = MISSING  # the agent that re-performs (tasks/agent/)
    db: str = "review.sqlite"  # the review database (python -m lfo.review db=...)
    artifacts: Optional[str] = None  # default artifacts/<task>/; its progress/ holds the model versions
    grades: Optional[str] = None  # optional CSV to import first: rater, clip, grade[, comment][, wrong_step]
    #: grades = learn the grades themselves (pairwise + final progress vs mean grade, the captures replayed,
    #: as ratings= does: rank_weight, point_weight, full_at, grade_epochs, data); thresholds = the two below
    objective: str = "grades"
    positive_above: float = 7.0  # objective=thresholds: mean grade above this -> positive
    negative_below: float = 3.0  # objective=thresholds: mean grade below this -> negative
    interactive: bool = True  # a rater's "went wrong at step k" mark -> the trajectory from step k on is a negative
    version: Optional[str] = None  # learn from and re-perform the clips of this model version (null = the most graded)
    out: Optional[str] = None  # folder for the new clips (default <artifacts>/clips-<new version>)
    epochs: int = 8  # fine-tuning epochs of the update
    lr: float = 0.001
    seed: int = 0
    planner: Optional[str] = None  # alias of agent
    time_budget: Optional[float] = 5.0  # planning seconds per demonstration
    sim: str = "2d"  # 3d = execute in MuJoCo physics before rendering; 2d = as planned
    view: Optional[str] = None  # 3d | topdown; null = the view of the rated clips
    inset: bool = True
    width: int = 640
    height: int = 480
    per_rater: Optional[int] = None  # A/B items per rater (null = all)
    ratings: Optional[str] = None  # an lfo.ratings/1 file: learn from its grades instead of the review database
    render: bool = True  # with ratings=: re-perform and render the rated layouts with the new model
    data: Optional[str] = None  # the grade objective: the captures replayed against forgetting (null = what lfo.train used)
    grade_epochs: int = 16  # the grade objective's epochs (lfo.pipeline.grades_feedback)
    rank_weight: float = 0.25  # the grade objective: weight of the pairwise (Bradley-Terry) term
    point_weight: float = 2.0  # the grade objective: weight of final progress against the mean grade
    full_at: float = 10.0  # the grade objective: the mean grade (0..10) whose final-progress target is 1
    success: Optional[list] = None  # the grade objective: [grade, progress] knot of the grade-to-level map
    #   (e.g. [7, 0.8]: a mean grade of 7 is pulled to final progress 0.8); null = linear
    guard_watch: int = 0  # the forgetting guard: every K-th training take of each action watched, not
    #   replayed (0 = off; docs/models.md "Human grades")


@dataclass
class EventsCommandConfig:
    """``python -m lfo.events``."""

    path: Optional[str] = None  # an ecat_learning XML file or a folder of them; relative to your cwd
    out: Optional[str] = None  # output JSON file (written atomically); null = print to stdout
    artifacts: str = "artifacts/events"  # the trained model is read from <artifacts>/model
    decoder: Optional[str] = None  # null = the model's own (crf | crf_seq | independent)


#: Each command's schema, stored as ``<command>_schema`` (its yaml's first default).
COMMANDS: dict[str, type] = {
    "perform": PerformConfig, "render": RenderConfig, "score": ScoreConfig,
    "classify": ClassifyConfig, "qsr": QsrConfig, "capture": CaptureConfig, "synth": SynthConfig,
    "replay": ReplayConfig, "review": ReviewConfig, "feedback": FeedbackConfig, "events": EventsCommandConfig,
}


#: Commands whose config has an ``agent`` group (registering the agents' schemas imports torch).
AGENT_COMMANDS = ("train", "perform", "render", "feedback")


@dataclass
class TuneConfig:
    """``python -m lfo.tune``: the progress model's hyper-parameters searched with Ray Tune (docs/tune.md)."""

    task: TaskConfig = MISSING  # the action whose progress model is tuned
    #: the settings every trial starts from (tasks/model/, model=FILE.yaml, model.*=...); the searched keys vary
    model: ModelConfig = field(default_factory=ModelConfig)
    #: null = the embedded synthetic default set (what lfo.train uses); rendered; or ECAT sessions
    data: Optional[str] = None
    #: the classifier's and, where model.features leaves it null, the progress models' set (lfo.features.FEATURE_SETS:
    #: qual | quant | both | qual_rel | qual_inv | qual_reld | qual_reld_orient | qual_start | qual_start_rel;
    #: docs/features.md); qual_reld_orient: the classifier's best on the 15-class recordings (docs/models.md)
    features: str = "qual_reld_orient"
    trials: int = 16  # configurations tried (the first is the base config when baseline=true)
    seeds: List[int] = field(default_factory=lambda: [0, 1, 2])  # the protocol's split seeds: one Tune iteration each
    #: the searched settings (lfo.pipeline.tune.SPACE; its ranges are there): a subset narrows the search
    space: List[str] = field(default_factory=lambda: ["network.hidden", "network.layers", "training.lr",
                                                      "training.weight_decay", "augmentation.rigid",
                                                      "augmentation.stopped"])
    baseline: bool = True  # the first trial is the base config itself, the figure the search has to beat
    styles: Optional[List[str]] = None  # synthetic-style performers in the objective (null = all; [] = none)
    takes: int = 4  # synthetic-style takes per action and style
    max_concurrent: int = 0  # trials at once (0 = one per ray.num_cpus of the cluster's CPUs)
    seed: int = 0  # seeds the search (Optuna's TPE sampler); each trial's training is seeded by its split seed
    trial_seconds: Optional[float] = None  # a trial past this many seconds stops after its current split seed
    time_budget: Optional[float] = None  # seconds for the whole search (null = until every trial has run)
    threads: int = 1  # torch CPU threads per trial
    out: Optional[str] = None  # default artifacts/<task>/tune/: best.yaml, trials.json, results.csv, trials.png
    ray: RayConfig = field(default_factory=RayConfig)  # the cluster (ray.address) and each trial's CPUs / GPUs


COMMANDS["tune"] = TuneConfig
