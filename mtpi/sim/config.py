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
