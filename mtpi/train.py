"""Train a policy on robot and / or human demonstrations.

    python -m mtpi.train policy=mtpi task=lift data.robot_path=data/lift_robot data.human_path=data/lift_human
    python -m mtpi.train experiment=smoke
    python -m mtpi.train ... out=runs/lift resume=true

Writes ``checkpoints/last.pt`` (EMA weights; evaluate with ``python -m mtpi.eval checkpoint=...``),
``metrics.jsonl`` and ``results.json`` into ``out`` (default: the Hydra run dir).
"""

from __future__ import annotations

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from mtpi.cli import config_choices, one_line_errors
from mtpi.config import register

register()


@hydra.main(config_path="../conf", config_name="train", version_base="1.3")
@one_line_errors
def main(cfg: DictConfig) -> None:
    from mtpi.training.pipeline import train

    result = train(cfg, list(HydraConfig.get().overrides.task), config_choices())
    m = result.get("metrics", {})
    parts = [
        f"{emb}: track {m[f'val/{emb}/track_px']:.2f} px (no motion {m[f'val/{emb}/no_motion_px']:.2f}), "
        f"final {m[f'val/{emb}/final_px']:.2f} px, grasp {100 * m[f'val/{emb}/grasp_acc']:.0f}%"
        for emb in ("robot", "human")
        if f"val/{emb}/track_px" in m
    ]
    print(f"trained {result.get('steps')} steps; validation " + "; ".join(parts or ["none"]))
    print(f"checkpoint: {result.get('checkpoint')}")


if __name__ == "__main__":
    main()
