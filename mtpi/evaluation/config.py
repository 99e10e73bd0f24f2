"""A closed-loop evaluation, as typed config (torch-free): which policy, which test scenes of which
split, how it is controlled, rendered and perturbed."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from mtpi.control.config import ControlConfig
from mtpi.core.seeds import SPLITS, check_seed
from mtpi.core.typed import plain
from mtpi.evaluation.protocol import require_protocol
from mtpi.sim.config import CameraConfig, PerturbConfig, TaskConfig


@dataclass
class EvalConfig:
    task: TaskConfig = field(default_factory=TaskConfig)
    policy: Any = None  # a policy group entry with _target_ (e.g. policy=oracle), a plain dict ...
    checkpoint: str | None = None  # ... or a trained policy's checkpoint
    control: ControlConfig = field(default_factory=ControlConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    perturb: PerturbConfig = field(default_factory=PerturbConfig)  # conf/perturb: robustness
    num_episodes: int = 50
    episodes: list[int] | None = None  # only these test scenes (indices < num_episodes), e.g.
    # the failures of an earlier evaluation, again with video=true
    seed: int = 0
    # which test scenes, each split its own seed stream (core/seeds.py): ``dev`` (explore and
    # choose settings on these), ``test`` (the earlier records' reported scenes), ``final`` (only
    # under a committed protocol: ``protocol=NAME``, docs/results/protocols/NAME.md)
    split: str = "dev"
    protocol: str | None = None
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
    # counted from runs without it: ``python -m mtpi.studies.still_stop RESULTS...``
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
        self.policy = plain(self.policy)  # its schema's dataclass (conf/policy/NAME.yaml)
        check_seed(self.seed)
        if self.episodes is None and self.num_episodes < 1:
            raise ValueError(f"num_episodes must be >= 1, got {self.num_episodes}")
        if self.episodes is not None and (not self.episodes or min(self.episodes) < 0):
            raise ValueError(f"episodes=[i, ...] needs indices >= 0, got {self.episodes}")
        if self.split not in SPLITS:
            raise ValueError(
                f"split must be one of {', '.join(SPLITS)} (test scenes to run), got {self.split!r}"
            )
        require_protocol(self.split, self.protocol)
        if self.workers < 1:
            raise ValueError(
                f"workers must be >= 1 (processes running episodes), got {self.workers}"
            )
        if self.stop_still_s < 0:
            raise ValueError(
                f"stop_still_s must be >= 0 seconds (0 = off), got {self.stop_still_s}"
            )
