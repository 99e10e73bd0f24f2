"""Evaluate a policy in closed loop on the robot.

    python -m mtpi.eval policy=oracle task=lift num_episodes=20 [policy.noise_px=2]
    python -m mtpi.eval checkpoint=PATH task=lift num_episodes=50 [video=true] [workers=2]
    python -m mtpi.eval checkpoint=PATH task=serve 'episodes=[3,17]' video=true   # two scenes again

Writes ``results.json`` (success rate, per-episode success / outcome / length / seed, outcome
counts, timing per stage)
and, with ``video=true``, ``videos/episode_NNN.mp4`` into the Hydra run dir.
"""

from __future__ import annotations

import functools
import json
import traceback
from pathlib import Path

from mtpi.cli import UserError, config_choices, one_line_errors, setup_rendering

setup_rendering()

import hydra  # noqa: E402
from hydra.core.hydra_config import HydraConfig  # noqa: E402
from omegaconf import DictConfig, OmegaConf  # noqa: E402

from mtpi.config import register, typed  # noqa: E402

register()


def _policy_factory(cfg: DictConfig):
    """A picklable zero-argument builder of the policy (each worker builds its own)."""
    from hydra.utils import instantiate

    from mtpi.policies.base import load_policy, read_checkpoint

    if cfg.checkpoint is not None:
        ckpt = read_checkpoint(cfg.checkpoint)  # fail here, once, with a one-line error
        if ckpt["task"] != cfg.task.name:
            raise UserError(
                f"checkpoint {cfg.checkpoint} was trained on task {ckpt['task']!r}, not {cfg.task.name!r}"
            )
        return functools.partial(load_policy, cfg.checkpoint)
    if cfg.policy is None:
        raise UserError("give a policy: checkpoint=PATH or policy=oracle")
    return functools.partial(instantiate, OmegaConf.to_container(cfg.policy, resolve=True))


def eval_settings(cfg: DictConfig, video_dir: str | None = None):
    """The evaluator's settings from an ``EvalConfig``."""
    from mtpi.evaluation import EvalSettings

    return EvalSettings(
        task=cfg.task.name,
        task_options={"direction": cfg.task.direction} if cfg.task.name == "drawer" else {},
        width=cfg.camera.width,
        height=cfg.camera.height,
        max_steps=cfg.max_steps or int(1.5 * cfg.task.max_steps),
        control=OmegaConf.to_object(cfg.control),
        video_dir=video_dir,
    )


def run_eval(
    cfg: DictConfig,
    run_dir: Path,
    overrides: list[str] | None = None,
    choices: dict[str, str] | None = None,
) -> dict:
    """Evaluate per an ``EvalConfig``; writes ``results.json`` (and videos) into ``run_dir``."""
    from mtpi.evaluation import evaluate

    typed(cfg)  # every value checked before anything runs
    indices = list(range(cfg.num_episodes)) if cfg.episodes is None else list(cfg.episodes)
    factory = _policy_factory(cfg)
    settings = eval_settings(cfg, str(run_dir / "videos") if cfg.video else None)
    run_dir.mkdir(parents=True, exist_ok=True)
    result = {"status": "failed", "overrides": overrides or [], "choices": choices or {}}
    try:
        metrics = evaluate(settings, factory, indices, cfg.seed, cfg.workers, cfg.progress)
        result.update(status="ok", metrics=metrics)
    except Exception:
        result["error"] = traceback.format_exc(limit=3)
        raise
    finally:
        (run_dir / "results.json").write_text(json.dumps(result, indent=2))
    print(summary(cfg.task.name, metrics) + f"; results in {run_dir / 'results.json'}")
    return metrics


def summary(task: str, metrics: dict) -> str:
    """Success with its 95% interval, the failures by outcome, the time per control cycle."""
    import numpy as np

    from mtpi.analysis.results import wilson_interval

    n = metrics["num_episodes"]
    k = sum(e["success"] for e in metrics["episodes"])
    lo, hi = wilson_interval(k, n)
    failures = ", ".join(f"{o} {c}" for o, c in metrics["outcomes"].items() if c and o != "success")
    closes = [e for e in metrics["episodes"] if "first_close_xy_cm" in e]
    grasp = (
        f"; gripper first closed {np.median([e['first_close_xy_cm'] for e in closes]):.1f} cm beside, "
        f"{np.median([e['first_close_z_cm'] for e in closes]):+.1f} cm above the item's centre "
        f"(medians of {len(closes)})"
        if closes
        else ""
    )
    t = metrics["timing_ms_per_cycle"]
    return (
        f"{task}: success {100 * k / n:.0f}% ({k}/{n}, 95% CI {100 * lo:.0f}-{100 * hi:.0f}%); "
        f"failures: {failures or 'none'} ({metrics['stuck_at_end']} stuck at the end){grasp}; "
        f"per cycle render {t['render']:.1f} ms, policy {t['policy']:.1f} ms, "
        f"geometry {t['geometry']:.2f} ms"
    )


@hydra.main(config_path="../conf", config_name="eval", version_base="1.3")
@one_line_errors
def main(cfg: DictConfig) -> None:
    run_eval(
        cfg,
        Path(HydraConfig.get().runtime.output_dir),
        list(HydraConfig.get().overrides.task),
        config_choices(),
    )


if __name__ == "__main__":
    main()
