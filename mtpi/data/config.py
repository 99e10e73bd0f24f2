"""The data side's typed config (torch-free): how a demonstration is recorded and labelled
(``EmbodimentConfig``, ``RecordConfig``, ``GraspLabelConfig``), a collection
(``CollectConfig``), and what training reads from the stores (``DataConfig``, ``AugmentConfig``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from omegaconf import MISSING

from mtpi.core import schema
from mtpi.core.seeds import check_seed
from mtpi.sim.config import (
    CameraConfig,
    DemoStyleConfig,
    TaskConfig,
    TrackerConfig,
    check_hand_anchor,
)

OTHER_TIPS = (8, 12, 16, 20)


@dataclass
class GraspLabelConfig:
    radius_px: float = 6.0
    consecutive: int = 3
    other_tips: list[int] = field(default_factory=lambda: list(OTHER_TIPS))
    # label only in the tasks that grasp their object (``TaskSpec.grasps``; the
    # paper: "for prehensile tasks"), 0 elsewhere; false: the mask heuristic in every task (it
    # fires where the thumb leads a push; the drawer stores of mtpi 0.1 were labelled so)
    prehensile_only: bool = True


@dataclass
class EmbodimentConfig:
    name: str = "???"
    style: DemoStyleConfig = field(default_factory=DemoStyleConfig)  # conf/style/
    tracker: TrackerConfig | None = None  # human only
    grasp_label: GraspLabelConfig = field(default_factory=GraspLabelConfig)
    # human only: the anchor keypoint, the wrist (the paper's) or a palm point placed where the
    # robot's anchor sits relative to its tool point (sim/hand.py PALM_ANCHOR); None: the
    # style's (conf/embodiment/human.yaml interpolates it, so the composed config shows it)
    hand_anchor: str | None = None

    def __post_init__(self):
        if self.hand_anchor is None:
            self.hand_anchor = self.style.hand_anchor
        if self.name not in (*schema.EMBODIMENTS, MISSING):
            raise ValueError(f"unknown embodiment {self.name!r}; choose robot or human")
        check_hand_anchor(self.hand_anchor, "embodiment.hand_anchor")


@dataclass
class RecordConfig:
    frame_skip: int = 2  # store every n-th control step (20 Hz control -> 10 fps)
    hold_frames: int = 3  # frames recorded after the demonstrator finishes
    camera: CameraConfig = field(default_factory=CameraConfig)

    def __post_init__(self):
        if self.frame_skip < 1:
            raise ValueError("record.frame_skip must be >= 1")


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
class AugmentConfig:
    enabled: bool = True
    brightness: float = 0.2  # factor drawn from 1 +- brightness
    contrast: float = 0.2  # factor drawn from 1 +- contrast, around each image's mean
    noise_std: float = 0.02  # Gaussian noise, fraction of full scale
    shift_px: int = 0  # max shift of image + keypoints together, pixels (0 = off)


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


def episodes_needed(n: int | None, val_demos: int) -> int:
    """Episodes a store must hold to train on ``n`` demos (None: all, at least one) beside its
    validation pool."""
    return val_demos + (n if n is not None else 1)
