"""One configuration end to end: collect (if missing) -> train -> closed-loop eval -> report.

    python -m mtpi.run experiment=quickstart
    python -m mtpi.run experiment=quickstart loss=kl data.human_demos=50   # any train override

A thin composition of ``mtpi.collect``, ``mtpi.train`` and ``mtpi.eval``, so sweeps can launch
it per configuration. In ``out``: ``train/`` (checkpoint, metrics), ``eval/results.json``,
``results.json`` (everything a sweep table needs), ``report.md`` and ``report.png`` (the
policy's predicted tracks on both views at successive plans of one test episode).
Re-running with ``out=DIR resume=true`` continues an interrupted run.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from mtpi.cli import UserError, config_choices, one_line_errors, setup_rendering

setup_rendering()

import hydra  # noqa: E402
import numpy as np  # noqa: E402
from hydra.core.hydra_config import HydraConfig  # noqa: E402
from omegaconf import DictConfig, OmegaConf  # noqa: E402

from mtpi.config import CollectConfig, EvalConfig, register, typed  # noqa: E402

register()


def collect_missing(cfg: DictConfig) -> dict:
    """Fill the robot / human stores named in ``data`` up to the episodes ``collect`` asks for."""
    from mtpi.collect import format_summary, run_collect

    summaries = {}
    for emb in ("robot", "human"):
        path, n = cfg.data[f"{emb}_path"], cfg.collect[f"{emb}_episodes"]
        if path is None or n == 0:
            continue
        c = OmegaConf.merge(
            OmegaConf.structured(CollectConfig),
            {
                "task": cfg.task,
                "embodiment": cfg.collect[emb],
                "record": cfg.collect.record,
                "out": path,
                "num_episodes": n,
                "seed": cfg.collect.seed,
                "workers": cfg.collect.workers,
                "max_retries": cfg.collect.max_retries,
                "progress": cfg.progress,
            },
        )
        summaries[emb] = run_collect(c)
        print(format_summary(summaries[emb]))
        if summaries[emb]["failed_episodes"]:
            raise UserError(f"{emb} demonstrations {summaries[emb]['failed_episodes']} failed")
    return summaries


def eval_config(cfg: DictConfig, checkpoint: str) -> DictConfig:
    e = cfg.evaluate
    return OmegaConf.merge(
        OmegaConf.structured(EvalConfig),
        {
            "task": cfg.task,
            "checkpoint": checkpoint,
            "control": e.control,
            "camera": cfg.collect.record.camera,
            "num_episodes": e.num_episodes,
            "seed": e.seed,
            "workers": e.workers,
            "video": e.video,
            "max_steps": e.max_steps,
            "progress": cfg.progress,
        },
    )


def report_picture(ecfg: DictConfig, path: Path, cycles: int = 4) -> bool:
    """Predicted tracks on both views at the first ``cycles`` plans of test episode 0; success."""
    import cv2

    from mtpi.data.collection import episode_seed
    from mtpi.eval import eval_settings
    from mtpi.evaluation import Evaluator, tracks_frame
    from mtpi.policies.base import load_policy

    settings = eval_settings(ecfg)
    ev = Evaluator(settings, load_policy(ecfg.checkpoint))
    frames = []
    try:
        result = ev.run_episode(
            0,
            episode_seed(ecfg.seed, "eval", 0),
            on_plan=lambda im, kp, pred: frames.append(tracks_frame(im, kp, pred.tracks)),
        )
    finally:
        ev.close()
    picked = [
        frames[i] for i in np.linspace(0, len(frames) - 1, min(cycles, len(frames))).astype(int)
    ]
    cv2.imwrite(str(path), cv2.cvtColor(np.concatenate(picked, axis=0), cv2.COLOR_RGB2BGR))
    return result["success"]


def retargeter_line(r: dict | None, noise_px: float) -> str:
    if not r or "val_noisy_px" not in r:
        return f"Retargeter: off ({(r or {}).get('skipped', 'retarget=off')})."
    line = (
        f"Retargeter: held-out human keypoints with U(±{noise_px:g} px) noise {r['val_noisy_px']:.2f}"
        f" px -> {r['val_denoised_px']:.2f} px after it (clean ones moved {r['val_clean_px']:.2f} px)"
    )
    if "robot_spacing_gap_px" in r:
        line += (
            f"; robot keypoint spacing vs human: {r['robot_spacing_gap_px']:.2f} px apart -> "
            f"{r['retargeted_spacing_gap_px']:.2f} px after retargeting"
        )
    return line + "."


def write_report(
    out: Path, cfg: DictConfig, train: dict, evaluation: dict, wall: dict, control: str
) -> str:
    """``report.md``: success, its failures by outcome, validation errors, data, times."""
    from mtpi.eval import summary

    m = train["metrics"]
    lines = [
        f"# mtpi run: {cfg.task.name}",
        "",
        f"Closed-loop success: **{100 * evaluation['success_rate']:.0f}%** "
        f"({sum(e['success'] for e in evaluation['episodes'])}/{evaluation['num_episodes']} "
        f"test scenes, seeds from the eval stream).",
        "",
        summary(cfg.task.name, evaluation) + ".",
        "",
        "| validation (held-out episodes) | track error px | final step px | no motion px | grasp acc |",
        "|---|---|---|---|---|",
    ]
    for emb in ("robot", "human"):
        if f"val/{emb}/track_px" in m:
            lines.append(
                f"| {emb} | {m[f'val/{emb}/track_px']:.2f} | {m[f'val/{emb}/final_px']:.2f} | "
                f"{m[f'val/{emb}/no_motion_px']:.2f} | {100 * m[f'val/{emb}/grasp_acc']:.0f}% |"
            )
    d = train["data"]
    lines += [
        "",
        f"Pixels of the {cfg.data.image_size} px training images. Data: "
        + ", ".join(
            f"{emb} {len(d[emb]['train_episodes'])} train / {len(d[emb]['val_episodes'])} val episodes"
            for emb in ("robot", "human")
            if d.get(emb)
        )
        + f"; {train['steps']} steps on {train['device']}.",
        "",
        retargeter_line(train.get("retargeter"), cfg.retarget.noise_px),
        "",
        "Wall time: " + ", ".join(f"{k} {v:.0f} s" for k, v in wall.items()) + ".",
        "",
        "![predicted tracks at successive plans of test episode 0](report.png)",
        "",
        f"Checkpoint: `{train['checkpoint']}`; evaluate again with "
        f"`python -m mtpi.eval checkpoint={train['checkpoint']} task={cfg.task.name} "
        f"control={control}`.",
    ]
    text = "\n".join(lines) + "\n"
    (out / "report.md").write_text(text)
    return text


@hydra.main(config_path="../conf", config_name="run", version_base="1.3")
@one_line_errors
def main(cfg: DictConfig) -> None:
    from mtpi.eval import run_eval
    from mtpi.training.pipeline import train

    typed(cfg)  # collect, train and evaluate settings all checked before anything runs
    out = Path(cfg.out)
    overrides = list(HydraConfig.get().overrides.task)
    done = out / "results.json"
    if cfg.resume and done.exists() and json.loads(done.read_text()).get("status") == "ok":
        print(f"{out}: this run already finished (see {out / 'report.md'}); nothing to do")
        return
    wall, t0 = {}, time.time()
    collected = collect_missing(cfg)
    wall["collect"] = time.time() - t0
    progress = {"progress": bool(cfg.progress and cfg.trainer.progress)}  # progress=false: no bars
    train_cfg = OmegaConf.merge(cfg, {"out": str(out / "train"), "trainer": progress})
    t0 = time.time()
    choices = config_choices()
    trained = train(train_cfg, overrides, choices)
    wall["train"] = time.time() - t0
    ecfg = eval_config(cfg, trained["checkpoint"])
    t0 = time.time()
    evaluation = run_eval(ecfg, out / "eval", overrides, choices)
    report_picture(ecfg, out / "report.png")
    wall["eval"] = time.time() - t0
    wall["total"] = sum(wall.values())
    result = {
        "status": "ok",
        "overrides": overrides,
        "choices": choices,
        "task": cfg.task.name,
        "metrics": {
            "success_rate": evaluation["success_rate"],
            **trained["metrics"],
        },
        "collect": collected,
        "train": {
            k: trained.get(k)
            for k in ("steps", "checkpoint", "device", "data", "retargeter", "diagnostics")
        },
        "eval_results": str(out / "eval" / "results.json"),
        "wall_s": wall,
    }
    (out / "results.json").write_text(json.dumps(result, indent=2))
    print(write_report(out, cfg, trained, evaluation, wall, choices["control@evaluate.control"]))
    print(f"report: {out / 'report.md'}")


if __name__ == "__main__":
    main()
