"""What a scene is made of, as typed config: the task (and its options) and the cameras."""

from __future__ import annotations

from dataclasses import dataclass

from omegaconf import MISSING

from mtpi.core import schema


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
class TaskConfig:
    name: str = "???"
    direction: str = "both"  # drawer only: left | right | both
    max_steps: int = 400  # control steps per attempt

    def __post_init__(self):
        if self.name not in (*schema.TASKS, MISSING):  # MISSING: the schema's own default
            raise ValueError(f"unknown task {self.name!r}; choose one of {', '.join(schema.TASKS)}")
        if self.direction not in schema.DIRECTIONS:
            raise ValueError(f"task.direction must be left, right or both, got {self.direction!r}")
        if self.max_steps < 1:
            raise ValueError(f"task.max_steps must be >= 1, got {self.max_steps}")

    def options(self) -> dict:
        """The env's task options (``make_env(..., task_options=...)``): the drawer's direction."""
        return {"direction": self.direction} if self.name == "drawer" else {}
