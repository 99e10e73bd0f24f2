"""What a scene is made of, as typed config: the task (and its options) and the cameras."""

from __future__ import annotations

from dataclasses import dataclass

from omegaconf import MISSING

from mtpi.core import schema
from mtpi.sim.tasks import task_spec

HAND_ANCHORS = ("wrist", "palm")  # the human anchor keypoint (sim/hand.py places the palm's)


def check_hand_anchor(value: str, key: str) -> None:
    """``value`` of config field ``key`` names a hand anchor, else a one-line ValueError."""
    if value not in HAND_ANCHORS:
        raise ValueError(f"{key} must be {' or '.join(HAND_ANCHORS)}, got {value!r}")


@dataclass
class CameraConfig:
    width: int = 128
    height: int = 128
    wrist: bool = True  # robot episodes also store the wrist camera (for the image baselines)
    viewpoint_jitter: bool = False  # per-episode random viewpoints (human video only)
    eye_jitter_m: float = 0.06
    target_jitter_m: float = 0.03
    shadows: bool = True


@dataclass
class PerturbConfig:
    """Seeded test-time changes of the scene (``conf/perturb``, the ``robustness`` sweep); all 0:
    the scenes as in training. Drawn per test scene, the same for every policy evaluated."""

    camera_eye_m: float = 0.0  # each calibrated camera's eye moved up to this far per axis
    camera_target_m: float = 0.0  # ... and the point it looks at (calibration re-read)
    light: float = (
        0.0  # light intensities scaled by a factor in [1 - light, 1 + light], light moved
    )
    appearance: float = (
        0.0  # object RGB shifted up to this per channel, table / floor tinted 1 ± this
    )

    def __post_init__(self):
        for name in ("camera_eye_m", "camera_target_m", "light", "appearance"):
            if getattr(self, name) < 0:
                raise ValueError(f"perturb.{name} must be >= 0, got {getattr(self, name)}")
        if self.light >= 1:
            raise ValueError(f"perturb.light must be < 1 (a factor 1 ± light), got {self.light}")

    @property
    def active(self) -> bool:
        return any((self.camera_eye_m, self.camera_target_m, self.light, self.appearance))


@dataclass
class DemoStyleConfig:
    """How a scripted demonstrator executes a task plan (``mtpi/sim/experts.py``): the execution
    part of the human-robot gap, as a knob, and which point of the hand stands for the robot's
    anchor keypoint (``hand_anchor``). Presets in ``conf/style/``: ``robot``, ``matched`` (the
    robot's values and the palm anchor, for the hand) and ``natural`` (the hand's default, with
    the paper's wrist anchor); any field can be set (``collect.human.embodiment.style.speed=0.25``).
    What the hand's geometry forces on the plan itself is not a style: ``docs/demonstrators.md``."""

    name: str = "custom"  # the preset it came from (a label in tables; the values decide)
    speed: float = 0.16  # m/s along the path
    speed_jitter: float = 0.0  # relative speed change, drawn per segment
    via_noise: float = 0.0  # m, uniform per coarse waypoint (not on precise ones)
    yaw_noise: float = 0.0  # rad, the hand's yaw offset, drawn per demo
    min_jerk: bool = False  # min-jerk segments, else constant speed
    push_speed_scale: float = 1.0  # the drawer push's speed and its cap, times the robot's
    push_height: float | None = None  # m, the drawer push's tool point above the table; None:
    # the plan's (tasks.drawer.env.DRAWER_PUSH_HEIGHT, where the gripper's leading finger meets the door)
    # the hand's tool point starts where the gripper's grip site rests (tasks.ROBOT_REST_GRIP),
    # else at the hand's own entry pose (MtpiEnv.hand_home, 6.6 cm away)
    start_at_robot_rest: bool = True
    # s: the hand's tool point follows its targets as a critically damped second-order system
    # of this time constant, as the arm's controller moves the gripper (0.16 s reproduces the
    # arm's path within 3 mm, docs/demonstrators.md); 0: it reaches each target in its step
    follow_tau: float = 0.16
    # a human embodiment's anchor keypoint unless it sets one (conf/embodiment/human.yaml:
    # ``hand_anchor: ${.style.hand_anchor}``): the wrist (the paper's) or the palm point where
    # the robot's anchor sits (matched); the store key has it as ``embodiment.hand_anchor``
    hand_anchor: str = "wrist"

    def __post_init__(self):
        check_hand_anchor(self.hand_anchor, "style.hand_anchor")
        if self.speed <= 0 or self.push_speed_scale <= 0:
            raise ValueError("style.speed and style.push_speed_scale must be > 0")
        if not 0 <= self.speed_jitter < 1:
            raise ValueError(f"style.speed_jitter must be in [0, 1), got {self.speed_jitter}")
        if self.via_noise < 0 or self.yaw_noise < 0:
            raise ValueError("style.via_noise and style.yaw_noise must be >= 0")
        if self.follow_tau < 0:
            raise ValueError(f"style.follow_tau must be >= 0 s (0: no lag), got {self.follow_tau}")
        if self.push_height is not None and self.push_height <= 0:
            raise ValueError(f"style.push_height must be > 0 m or null, got {self.push_height}")


@dataclass
class TaskConfig:
    name: str = "???"
    # drawer only: left | right | both (drawn per episode) | alternate (episode i pushes
    # schema.ALTERNATE[i % 2]: exactly half the episodes each way)
    direction: str = "both"
    max_steps: int = 400  # control steps per attempt

    def __post_init__(self):
        if self.name != MISSING:  # MISSING: the schema's own default
            task_spec(self.name)  # ValueError naming the tasks if there is no such task
        if self.direction not in (*schema.DIRECTIONS, "alternate"):
            raise ValueError(
                f"task.direction must be left, right, both or alternate, got {self.direction!r}"
            )
        if self.max_steps < 1:
            raise ValueError(f"task.max_steps must be >= 1, got {self.max_steps}")

    def options(self, index: int | None = None) -> dict:
        """The env's task options (``make_env(..., task_options=...)``): the fields its
        ``TaskSpec.options`` names (the drawer's direction). With ``index``, those of episode
        ``index``: ``direction=alternate`` becomes ``schema.ALTERNATE[index % 2]``."""
        opts = {k: getattr(self, k) for k in task_spec(self.name).options}
        if index is not None and opts.get("direction") == "alternate":
            opts["direction"] = schema.ALTERNATE[index % len(schema.ALTERNATE)]
        return opts


@dataclass
class TrackerConfig:
    noise_px: float = 0.8
    jitter_px: float = 1.0
    jitter_corr: float = 0.85
    drop_prob: float = 0.02
    drop_len: int = 3
