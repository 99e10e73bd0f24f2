"""Train a policy on robot and / or human demonstrations.

    python -m mtpi.train policy=mtpi task=lift data.robot_path=data/lift_robot data.human_path=data/lift_human
    python -m mtpi.train experiment=smoke
    python -m mtpi.train ... out=runs/lift resume=true

Writes ``checkpoints/last.safetensors`` (EMA weights; evaluate with ``python -m mtpi.eval checkpoint=...``),
``metrics.jsonl`` and ``results.json`` into ``out`` (default: the Hydra run dir). The work is
``mtpi.training.pipeline.train``.
"""

from __future__ import annotations

from omegaconf import DictConfig

from mtpi.cli import config_choices, entry_point, hydra_overrides


@entry_point("train")
def main(cfg: DictConfig) -> None:
    from mtpi.training.pipeline import train
    from mtpi.training.validation import validation_line

    result = train(cfg, hydra_overrides(), config_choices())
    print(f"trained {result.get('steps')} steps; validation {validation_line(result['metrics'])}")
    print(f"checkpoint: {result.get('checkpoint')}")


if __name__ == "__main__":
    main()
