"""Structured config schemas, registered with Hydra's ConfigStore so typos fail loudly.

Each entry point's yaml in ``conf/`` starts from one of these schemas; group files (``task/``,
``embodiment/``) are merged onto the typed fields and validated.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING

from mtpi.control import ControlConfig
from mtpi.core.seeds import SPLITS
from mtpi.data.augment import AugmentConfig
from mtpi.data.recorder import EmbodimentConfig, RecordConfig
from mtpi.models.retargeter import RetargetConfig
from mtpi.sim.config import CameraConfig, PerturbConfig, TaskConfig
from mtpi.training.loggers import LoggerConfig
from mtpi.training.trainer import TrainerConfig


def check_seed(seed: int) -> None:
    """Seeds feed numpy's SeedSequence (core/seeds.py), which takes non-negative integers."""
    if seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got seed={seed}")


@dataclass
class CollectConfig:
    task: TaskConfig = field(default_factory=TaskConfig)
    embodiment: EmbodimentConfig = field(default_factory=EmbodimentConfig)
    record: RecordConfig = field(default_factory=RecordConfig)
    out: str | None = MISSING  # path of the episode store (created, or resumed if it exists)
    num_episodes: int = 20
    seed: int = 0
    workers: int = 1
    max_retries: int = 5
    progress: bool = True

    def __post_init__(self):
        check_seed(self.seed)
        if self.num_episodes < 0 or self.workers < 1 or self.max_retries < 0:
            raise ValueError("num_episodes must be >= 0, workers >= 1 and max_retries >= 0")


@dataclass
class EvalConfig:
    task: TaskConfig = field(default_factory=TaskConfig)
    policy: Any = None  # a policy group entry with _target_ (e.g. policy=oracle) ...
    checkpoint: str | None = None  # ... or a trained policy's checkpoint
    control: ControlConfig = field(default_factory=ControlConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    perturb: PerturbConfig = field(default_factory=PerturbConfig)  # conf/perturb: robustness
    num_episodes: int = 50
    episodes: list[int] | None = None  # only these test scenes (indices < num_episodes), e.g.
    # the failures of an earlier evaluation, again with video=true
    seed: int = 0
    # which test scenes: ``dev`` (choose settings on these) or ``test`` (report these); each its
    # own seed stream (core/seeds.py), so a test scene was never looked at while tuning
    split: str = "dev"
    workers: int = 1
    video: bool = False
    resume: bool = False  # a run dir whose results.json says ok is not evaluated again (sweeps)
    # paint the robot over in the views the policy sees; None: as the checkpoint was trained
    # (its data.mask_embodiment)
    mask_embodiment: bool | None = None
    max_steps: int | None = None  # control steps per episode; default 1.5x task.max_steps
    # end a failing episode once the arm, after it first moved, has stood still (< 1 cm) for this
    # many seconds, instead of at max_steps (0 = never). Every episode records when it would have
    # stopped for the windows of sim/outcomes.py (``first_still_step``); its cost in successes is
    # counted from runs without it: ``python -m mtpi.analysis.still_stop RESULTS...``
    stop_still_s: float = 5.0
    # each episode records its plans (``trace``): the step, the grip site, where the plan's
    # executed part ends and where its last target is, the gripper, the task object (metres),
    # how many predicted steps the track gates held
    trace: bool = False
    progress: bool = True

    @property
    def episode_steps(self) -> int:
        """Control steps per test episode (``max_steps``, default 1.5x the demonstrator's)."""
        return self.max_steps or int(1.5 * self.task.max_steps)

    def __post_init__(self):
        check_seed(self.seed)
        if self.episodes is None and self.num_episodes < 1:
            raise ValueError(f"num_episodes must be >= 1, got {self.num_episodes}")
        if self.episodes is not None and (not self.episodes or min(self.episodes) < 0):
            raise ValueError(f"episodes=[i, ...] needs indices >= 0, got {self.episodes}")
        if self.split not in SPLITS:
            raise ValueError(
                f"split must be one of {', '.join(SPLITS)} (test scenes to run), got {self.split!r}"
            )
        if self.workers < 1:
            raise ValueError(
                f"workers must be >= 1 (processes running episodes), got {self.workers}"
            )
        if self.stop_still_s < 0:
            raise ValueError(
                f"stop_still_s must be >= 0 seconds (0 = off), got {self.stop_still_s}"
            )


@dataclass
class DataConfig:
    robot_path: str | None = None  # episode store of robot demos (at least one path is needed)
    human_path: str | None = None  # episode store of human-hand demos
    # demos trained on: a seeded random subset, nested across counts (None = all but the
    # validation pool); the store must hold robot_demos + val_demos episodes
    robot_demos: int | None = None
    human_demos: int | None = None
    human_fraction: float = 0.5  # share of human samples in each batch
    val_demos: int = 2  # per embodiment: the store's first episodes, never trained on
    val_samples: int = 256  # windows per embodiment scored at each validation
    image_size: int = 128  # images resized to S x S, keypoints scaled with them
    horizon: int = 16  # H future steps
    # paint over the robot arm / human hand in the views (masks from FK + the robot model and
    # from the tracked hand joints: data/embodiment_mask.py); evaluation paints the robot too
    mask_embodiment: bool = False
    # fill gaps of at most this many frames in each keypoint's track by linear interpolation
    # before windows are cut (0: none; the collect summary counts the gaps: data/gaps.py)
    fill_gaps: int = 0
    augment: AugmentConfig = field(default_factory=AugmentConfig)

    def __post_init__(self):
        if self.image_size < 16:
            raise ValueError(f"data.image_size must be >= 16 pixels, got {self.image_size}")
        if self.horizon < 1:
            raise ValueError(f"data.horizon must be >= 1 track steps, got {self.horizon}")
        if self.fill_gaps < 0:
            raise ValueError(f"data.fill_gaps must be >= 0 frames, got {self.fill_gaps}")
        if not 0.0 <= self.human_fraction <= 1.0:
            raise ValueError(f"data.human_fraction must be in [0, 1], got {self.human_fraction}")
        for name in ("robot_demos", "human_demos", "val_demos"):
            n = getattr(self, name)
            if n is not None and n < 0:
                raise ValueError(f"data.{name} must be >= 0 (or null for all), got {n}")


@dataclass
class LossConfig:
    kl_weight: float = 0.0  # loss=kl (the paper's lambda_KL = 1)
    da_weight: float = 0.0  # loss=da
    kl_statistic: str = "pooled"  # pooled (per-dimension batch statistics) | per_sample (authors')
    kl_noise_floor: bool = True  # align only beyond the KL two random halves of a batch reach
    kl_warmup: float = 0.0  # fraction of training over which the KL weight ramps up from 0


@dataclass
class TrainConfig:
    task: TaskConfig = field(default_factory=TaskConfig)
    policy: Any = MISSING  # policy group entry (_target_), e.g. policy=mtpi
    data: DataConfig = field(default_factory=DataConfig)
    retarget: RetargetConfig = field(default_factory=RetargetConfig)
    loss: LossConfig = field(default_factory=LossConfig)
    trainer: TrainerConfig = field(default_factory=TrainerConfig)
    logger: LoggerConfig = field(default_factory=LoggerConfig)
    out: str = MISSING  # run directory (checkpoints/, metrics.jsonl, results.json)
    seed: int = 0
    resume: bool = False  # continue the run in `out` (starts fresh if there is none)
    overwrite: bool = False  # replace a run already in `out`

    def __post_init__(self):
        check_seed(self.seed)


@dataclass
class RunCollectConfig:
    """What ``mtpi.run`` collects when a store is missing: one collect config per embodiment
    (``conf/run.yaml`` points their task and store at the run's ``task`` and ``data.*_path``)."""

    robot: CollectConfig = field(default_factory=CollectConfig)
    human: CollectConfig = field(default_factory=CollectConfig)


@dataclass
class RunConfig(TrainConfig):
    """``mtpi.run``: collect (if missing) -> train -> evaluate -> report, in ``out``."""

    collect: RunCollectConfig = field(default_factory=RunCollectConfig)
    evaluate: EvalConfig = field(default_factory=EvalConfig)  # its checkpoint: the trained one
    cache_dir: str = "data/cache"  # the stores ${mtpi.store:collect.robot} names (data/cache.py)
    progress: bool = True


def typed(cfg):
    """The config as its schema's dataclasses (each ``__post_init__`` checks its values); a
    bad value or a missing required one becomes a one-line :class:`UserError`."""
    from omegaconf import OmegaConf
    from omegaconf.errors import MissingMandatoryValue, OmegaConfBaseException

    from mtpi.core.errors import UserError

    try:
        return OmegaConf.to_object(cfg)
    except MissingMandatoryValue as e:
        raise UserError(f"{e.full_key}= is required (it has no default); give it a value") from None
    except (ValueError, OmegaConfBaseException) as e:
        raise UserError(str(e).splitlines()[0]) from None


def register() -> None:
    """The schemas in Hydra's ConfigStore, and the ``${mtpi.*:...}`` resolvers (one place:
    ``mtpi.cli.register_resolvers``)."""
    from mtpi.cli import register_resolvers

    register_resolvers()
    cs = ConfigStore.instance()
    cs.store(name="collect_schema", node=CollectConfig)
    cs.store(name="eval_schema", node=EvalConfig)
    cs.store(name="train_schema", node=TrainConfig)
    cs.store(name="run_schema", node=RunConfig)


__all__ = ["CameraConfig", "CollectConfig", "EvalConfig", "RunConfig", "TrainConfig", "register"]
