"""Metrics logging: a local JSONL file always, wandb when ``logger=wandb`` (offline by default).

Each line of ``metrics.jsonl`` is ``{"step": n, "time_s": ..., <name>: value, ...}``.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from mtpi.training.config import LoggerConfig

# the logged values that read the clock, not the training: two runs of one job differ in them
CLOCK_METRICS = frozenset({"time_s", "train/samples_per_s", "train/data_fraction"})


class RunLogger:
    def __init__(self, out_dir: Path, cfg: LoggerConfig, run_config: dict, resume: bool):
        if cfg.name not in ("jsonl", "wandb"):
            raise ValueError(f"logger.name must be jsonl or wandb, got {cfg.name!r}")
        Path(out_dir).mkdir(parents=True, exist_ok=True)
        self.path = Path(out_dir) / "metrics.jsonl"
        self.file = self.path.open("a" if resume else "w")
        self.t0 = time.time()
        self.wandb = None
        if cfg.name == "wandb":
            import wandb

            id_file = Path(out_dir) / "wandb_id"
            run_id = id_file.read_text().strip() if resume and id_file.exists() else None
            self.wandb = wandb.init(
                project=cfg.project,
                entity=cfg.entity,
                mode=cfg.mode,
                dir=str(out_dir),
                name=cfg.run_name,
                group=cfg.group,
                tags=[t[:64] for t in cfg.tags] or None,  # wandb's limit per tag
                config=run_config,
                id=run_id,
                resume="allow" if run_id else None,
            )
            id_file.write_text(self.wandb.id)

    def log(self, step: int, metrics: dict) -> None:
        row = {"step": step, "time_s": round(time.time() - self.t0, 3), **metrics}
        self.file.write(json.dumps(row) + "\n")
        self.file.flush()
        if self.wandb is not None:
            self.wandb.log(metrics, step=step)

    def close(self) -> None:
        self.file.close()
        if self.wandb is not None:
            self.wandb.finish()
            self.wandb = None


def read_metrics(path: str | Path) -> list[dict]:
    """All rows of a ``metrics.jsonl`` file, in the order logged; a line cut by a kill (the last
    one written before it) is skipped."""
    rows = []
    for line in Path(path).read_text().splitlines():
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return rows


def metrics_by_step(path: str | Path) -> dict[int, dict]:
    """A ``metrics.jsonl`` file as step -> every value logged at it (clocks included); a step
    logged on several lines or by two processes (a resumed run) merges; {} without the file."""
    log: dict[int, dict] = {}
    for row in read_metrics(path) if Path(path).exists() else []:
        log.setdefault(row.pop("step"), {}).update(row)
    return log
