"""What a training run is, as typed config (torch-free): the optimisation (``TrainerConfig``),
its logging (``LoggerConfig``) and a whole run
(``TrainConfig``: task, policy, data, retargeter, loss, trainer, logger)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from omegaconf import MISSING

from mtpi.core.seeds import check_seed
from mtpi.core.typed import plain
from mtpi.data.config import DataConfig
from mtpi.models.config import LossConfig, RetargetConfig
from mtpi.sim.config import TaskConfig


@dataclass
class TrainerConfig:
    steps: int = 20000  # optimizer steps
    batch_size: int = 64
    lr: float = 1e-4
    weight_decay: float = 1e-6
    warmup_steps: int = 500
    grad_clip: float = 5.0  # max gradient norm (0 = off)
    ema_power: float = 0.75
    ema_max_decay: float = 0.9999
    log_every: int = 50
    val_every: int = 1000  # 0 = only at the end
    ckpt_every: int = 1000
    # also keep the checkpoint of every N-th step as checkpoints/step_NNNNNN.safetensors (0: only
    # last.safetensors): a series to evaluate along training (mtpi.eval checkpoint=...)
    keep_every: int = 0
    num_workers: int = 0  # DataLoader worker processes (windows are in memory: 0 is usually best)
    # batches prepared ahead in a background thread; None = 2 on CUDA, 0 (inline) on the CPU,
    # where the thread's kernels compete with the step's for the same cores (measured: slower)
    prefetch: int | None = None
    device: str = "auto"  # auto (cuda when present) | cpu | cuda
    progress: bool = True
    probe_grads: bool = True  # per-term gradient norms on the encoder at each log step
    alarm_low: float = 0.05  # feature std below this x its running median: collapse warning
    alarm_high: float = 20.0  # ... above this x: inflation warning

    def __post_init__(self):
        if self.steps < 1 or self.batch_size < 1:
            raise ValueError(
                f"trainer.steps and batch_size must be >= 1, got {self.steps}, {self.batch_size}"
            )
        if self.lr <= 0 or self.weight_decay < 0 or self.warmup_steps < 0 or self.grad_clip < 0:
            raise ValueError(
                f"trainer.lr must be > 0 and weight_decay, warmup_steps, grad_clip >= 0, got "
                f"lr={self.lr}, weight_decay={self.weight_decay}, warmup_steps={self.warmup_steps}, "
                f"grad_clip={self.grad_clip}"
            )
        if self.log_every < 1 or self.ckpt_every < 1 or self.val_every < 0 or self.keep_every < 0:
            raise ValueError(
                "trainer.log_every and ckpt_every must be >= 1, val_every and keep_every >= 0"
            )


@dataclass
class LoggerConfig:
    name: str = "jsonl"  # jsonl | wandb
    project: str = "mtpi"
    entity: str | None = None
    mode: str = "offline"  # wandb mode: offline (default, no network) | online | disabled
    run_name: str | None = None
    group: str | None = None  # wandb group: a sweep's runs (sweeps set it to the sweep's name)
    tags: list[str] = field(default_factory=list)  # wandb tags: a sweep job's overrides (its cell)


@dataclass
class TrainConfig:
    task: TaskConfig = field(default_factory=TaskConfig)
    policy: Any = MISSING  # policy group entry (_target_), e.g. policy=mtpi: a plain dict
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
        self.policy = plain(self.policy)  # its schema's dataclass (conf/policy/NAME.yaml)
        check_seed(self.seed)
