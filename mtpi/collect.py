"""Collect demonstrations into an episode store.

    python -m mtpi.collect task=lift embodiment=human num_episodes=20 seed=0 out=data/lift_human

Re-running the same command resumes: episodes already in the store are kept and only the missing
ones are collected. The summary is printed and written to ``results.json`` in the run dir.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from mtpi.cli import UserError, one_line_errors, setup_rendering

setup_rendering()

import hydra  # noqa: E402
from hydra.core.hydra_config import HydraConfig  # noqa: E402
from omegaconf import DictConfig, OmegaConf  # noqa: E402

from mtpi.config import register, typed  # noqa: E402

register()


def validate(cfg):
    """The checked ``CollectConfig`` object (each config's own checks: task, embodiment,
    direction, counts, ...); one-line errors."""
    if OmegaConf.is_missing(cfg, "out"):
        raise UserError("out= is required: the episode store path, e.g. out=data/lift_robot")
    return typed(cfg)


def format_summary(s: dict) -> str:
    if s["attempts"] == 0:
        return (
            f"{s['task']}/{s['embodiment']}: {s['in_store']} episodes in store, nothing to collect"
        )
    agree = s["grasp_label_agreement"]
    return (
        f"{s['task']}/{s['embodiment']}: {s['collected']} collected now, {s['in_store']} in store "
        f"(requested {s['requested']}); retries {s['retries']} "
        f"(demonstrator success {100 * s['demo_success_rate']:.0f}%); "
        f"mean length {s['mean_length_frames']:.1f} frames; {s['frames_per_s']:.1f} frames/s; "
        f"grasp-label agreement {'n/a' if agree is None else f'{100 * agree:.1f}%'}"
    )


def run_collect(cfg) -> dict:
    """Validate a collect config (``conf/collect.yaml``) and fill its store; returns the summary."""
    from mtpi.data.collection import collect

    obj = validate(cfg)
    return collect(
        out=obj.out,
        task=obj.task,
        embodiment=obj.embodiment,
        record=obj.record,
        num_episodes=obj.num_episodes,
        seed=obj.seed,
        workers=obj.workers,
        max_retries=obj.max_retries,
        progress=obj.progress,
    )


@hydra.main(config_path="../conf", config_name="collect", version_base="1.3")
@one_line_errors
def main(cfg: DictConfig) -> None:
    summary = run_collect(cfg)
    print(format_summary(summary))
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    result = {
        "status": "ok",
        "metrics": summary,
        "overrides": list(HydraConfig.get().overrides.task),
    }
    (run_dir / "results.json").write_text(json.dumps(result, indent=2))
    if summary["failed_episodes"]:
        print(
            f"error: episodes {summary['failed_episodes']} failed after all retries",
            file=sys.stderr,
        )
        sys.exit(1)


if __name__ == "__main__":
    main()
