"""``report.md`` of one ``mtpi.run``: closed-loop success and its failures, validation errors,
the data and retargeter figures, times, and the picture of the plans the evaluation drew."""

from __future__ import annotations

from pathlib import Path

from mtpi.config import RunConfig
from mtpi.evaluation.summary import summary
from mtpi.training.validation import validation_by_embodiment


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
    out: Path, cfg: RunConfig, train: dict, evaluation: dict, wall: dict, control: str
) -> str:
    """``report.md``: success, its failures by outcome, validation errors, data, times."""
    val = validation_by_embodiment(train["metrics"])
    lines = [
        f"# mtpi run: {cfg.task.name}",
        "",
        f"Closed-loop success: **{100 * evaluation['success_rate']:.0f}%** "
        f"({sum(e['success'] for e in evaluation['episodes'])}/{evaluation['num_episodes']} "
        f"scenes of the {evaluation.get('split', 'dev')} split).",
        "",
        summary(cfg.task.name, evaluation) + ".",
        "",
        *validation_table(val),
    ]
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
        "![predicted tracks at successive plans of the first test scene](eval/plans.png)",
        "",
        f"Checkpoint: `{train['checkpoint']}`; evaluate again with "
        f"`python -m mtpi.eval checkpoint={train['checkpoint']} task={cfg.task.name} "
        f"control={control}`.",
    ]
    text = "\n".join(lines) + "\n"
    (out / "report.md").write_text(text)
    return text


def validation_table(val: dict[str, dict]) -> list[str]:
    """Markdown rows of the held-out errors per embodiment (tracks, or end-effector actions)."""
    if any("track_px" in m for m in val.values()):
        rows = [
            "| validation (held-out episodes) | track error px | final step px | no motion px "
            "| grasp acc |",
            "|---|---|---|---|---|",
        ]
        return rows + [
            f"| {emb} | {m['track_px']:.2f} | {m['final_px']:.2f} | {m['no_motion_px']:.2f} | "
            f"{100 * m['grasp_acc']:.0f}% |"
            for emb, m in val.items()
        ]
    rows = [
        "| validation (held-out episodes) | path error mm | no motion mm | rotation error deg "
        "| no motion deg | gripper acc |",
        "|---|---|---|---|---|---|",
    ]
    return rows + [
        f"| {emb} | {m['action_pos_mm']:.1f} | {m['no_motion_pos_mm']:.1f} | "
        f"{m['action_rot_deg']:.1f} | {m['no_motion_rot_deg']:.1f} | {100 * m['grip_acc']:.0f}% |"
        for emb, m in val.items()
    ]
