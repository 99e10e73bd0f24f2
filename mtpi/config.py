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
from mtpi.data.collection import CameraConfig, EmbodimentConfig, RecordConfig, TaskConfig


@dataclass
class CollectConfig:
    task: TaskConfig = field(default_factory=TaskConfig)
    embodiment: EmbodimentConfig = field(default_factory=EmbodimentConfig)
    record: RecordConfig = field(default_factory=RecordConfig)
    out: str = MISSING  # path of the episode store (created, or resumed if it exists)
    num_episodes: int = 20
    seed: int = 0
    workers: int = 1
    max_retries: int = 5
    progress: bool = True


@dataclass
class EvalConfig:
    task: TaskConfig = field(default_factory=TaskConfig)
    policy: Any = None  # a policy group entry with _target_ (e.g. policy=oracle) ...
    checkpoint: str | None = None  # ... or a trained policy's checkpoint
    control: ControlConfig = field(default_factory=ControlConfig)
    camera: CameraConfig = field(default_factory=CameraConfig)
    num_episodes: int = 50
    seed: int = 0
    workers: int = 1
    video: bool = False
    max_steps: int | None = None  # control steps per episode; default 1.5x task.max_steps
    progress: bool = True


def register() -> None:
    cs = ConfigStore.instance()
    cs.store(name="collect_schema", node=CollectConfig)
    cs.store(name="eval_schema", node=EvalConfig)


__all__ = ["CameraConfig", "CollectConfig", "EvalConfig", "register"]
