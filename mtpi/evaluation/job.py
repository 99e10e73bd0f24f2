"""Evaluate per an ``EvalConfig``: build the policy (from a checkpoint or its ``_target_``), run
the test scenes, write ``results.json`` (and videos, a picture of the plans) into a run dir."""

from __future__ import annotations

import dataclasses
import functools
import logging
import re
import traceback
from collections.abc import Sequence
from pathlib import Path

from mtpi.core.errors import UserError
from mtpi.core.provenance import code_version, cpu_info, package_versions
from mtpi.core.records import write_record
from mtpi.evaluation.config import EvalConfig
from mtpi.evaluation.evaluator import evaluate
from mtpi.evaluation.protocol import check_protocol
from mtpi.evaluation.summary import summary

log = logging.getLogger(__name__)


def prepare(cfg: EvalConfig, overrides: Sequence[str] = ()):
    """``(cfg, factory, target, trained)``: the config with ``mask_embodiment`` decided (None: as
    the checkpoint was trained), a picklable zero-argument builder of the policy (each worker
    builds its own), the policy's class (``_target_``) and which model it is (the checkpoint's
    training seed and demo counts; {} for a policy without one). ``overrides``: the command
    line's, to name one that would have no effect."""

    from mtpi.core.checkpoint import read_checkpoint_info
    from mtpi.policies.learned import load_policy
    from mtpi.policies.registry import check_arguments, check_stored_policy, instantiate_policy
    from mtpi.sim.cameras import views_differ
    from mtpi.sim.tasks import task_spec
    from mtpi.sim.tasks.spec import DEFAULT_CAMERAS

    if cfg.checkpoint is not None:
        refuse_ignored_policy(
            cfg.policy,
            overrides,
            f"with checkpoint={cfg.checkpoint}: the policy and all its settings come from the "
            "checkpoint (drop the override; to change the policy, train it again)",
        )
        ckpt = read_checkpoint_info(cfg.checkpoint)  # fail here, once, with a one-line error
        check_stored_policy(ckpt["policy_config"], f"checkpoint {cfg.checkpoint}")
        if ckpt["task"] != cfg.task.name:
            raise UserError(
                f"checkpoint {cfg.checkpoint} was trained on task {ckpt['task']!r}, "
                f"not {cfg.task.name!r}"
            )
        moved = (
            views_differ(ckpt["cameras"], cfg.task.name)
            if ckpt.get("cameras")  # before checkpoints kept them, every task had the default views
            else (
                None if task_spec(cfg.task.name).cameras == DEFAULT_CAMERAS else "the default views"
            )
        )
        if moved:  # a model trained on other views
            raise UserError(
                f"checkpoint {cfg.checkpoint} was trained with other {cfg.task.name} views ({moved}); "
                "evaluate it with the code that trained it, or train again"
            )
        check_revision(ckpt.get("revision"), cfg.task.name, cfg.checkpoint)
        check_frame_rate(ckpt.get("fps"), cfg.control.steps_per_track_step, cfg.checkpoint)
        factory = functools.partial(load_policy, cfg.checkpoint)
        target = ckpt["policy_config"]["_target_"]
        train_cfg = ckpt.get("config", {})
        data = train_cfg.get("data", {})
        trained_masked = data.get("mask_embodiment", False)
        trained = {
            "seed": train_cfg.get("seed"),
            "robot_demos": data.get("robot_demos"),
            "human_demos": data.get("human_demos"),
        }
    elif cfg.policy is not None:
        check_arguments(cfg.policy)
        factory = functools.partial(instantiate_policy, cfg.policy)
        target, trained_masked, trained = cfg.policy["_target_"], False, {}
    else:
        raise UserError("give a policy: checkpoint=PATH or policy=oracle")
    mask = trained_masked if cfg.mask_embodiment is None else cfg.mask_embodiment
    return dataclasses.replace(cfg, mask_embodiment=bool(mask)), factory, target, trained


def refuse_ignored_policy(policy, overrides: Sequence[str], why: str, where: str = "") -> None:
    """UserError if a policy is given where none is used (``mtpi.eval checkpoint=...``: the
    policy and all its settings come from the checkpoint), naming the override that gave it
    (``policy=NAME``, ``+policy.encoder.X=...``) and ``why`` it has no effect. ``where``: the
    path to that policy's config in the overrides (``evaluate.`` in mtpi.run)."""
    if policy is None:
        return
    given = [o for o in overrides if sets_policy(o, where)]
    raise UserError(f"{given[0] if given else f'{where}policy'} has no effect {why}")


def sets_policy(override: str, where: str = "") -> bool:
    """Whether an override sets (part of) the policy at ``{where}policy``: ``policy=oracle``,
    ``+policy.encoder.weights_pth=...``, ``+encoder@policy.encoder=...``, ``+encoder=small_cnn``
    (whose files say ``# @package policy.encoder``)."""
    key, _, option = override.lstrip("+~").partition("=")
    parts = key.split("@") + [declared_package(key, option)]
    want = f"{where}policy"
    return any(part == want or part.startswith(f"{want}.") for part in parts if part)


def declared_package(group: str, option: str) -> str | None:
    """The ``# @package`` a config group's option file declares (None: none, or no such file)."""
    from mtpi.core.paths import CONF

    path = CONF / group / f"{option}.yaml"
    if "@" in group or not option or not path.is_file():
        return None
    found = re.search(r"^# @package (\S+)", path.read_text(), re.M)
    return found.group(1) if found else None


def check_revision(revision: int | None, task: str, checkpoint: str) -> None:
    """Refuse a model trained on another revision of ``task``'s scene or demonstrator
    (``TaskSpec.revision``). None: a checkpoint from before it kept one (revision 1)."""
    from mtpi.sim.tasks import task_spec

    trained, now = revision or 1, task_spec(task).revision
    if trained != now:
        raise UserError(
            f"checkpoint {checkpoint} was trained on revision {trained} of the {task} scene and "
            f"its demonstrator, this code has revision {now}; evaluate it with the code that "
            "trained it, or train again"
        )


def check_frame_rate(fps: float | None, steps_per_track_step: int, checkpoint: str) -> None:
    """One predicted step is one stored frame (``record.frame_skip`` control steps at
    ``CONTROL_HZ``): refuse a control that would play the model's steps at another rate. None:
    a checkpoint from before it kept its frame rate (every store then had 10 fps)."""
    from mtpi.sim.outcomes import CONTROL_HZ

    if fps is None or steps_per_track_step * fps == CONTROL_HZ:
        return
    want = CONTROL_HZ / fps
    raise UserError(
        f"checkpoint {checkpoint} was trained on {fps:g} fps frames, one per predicted step: "
        f"at {CONTROL_HZ} Hz control that is control.steps_per_track_step={want:g}, not "
        f"{steps_per_track_step}"
    )


def machine() -> dict:
    """What evaluated: the versions of the packages that decide a result, the CPU instruction
    set torch's kernels used, the CPU."""
    import torch

    return {
        "torch_version": torch.__version__,
        "versions": package_versions(),
        "cpu_capability": torch.backends.cpu.get_cpu_capability(),
        "cpu": cpu_info(),
    }


def run_eval(
    cfg: EvalConfig,
    run_dir: Path,
    overrides: list[str] | None = None,
    choices: dict[str, str] | None = None,
    picture: bool = False,
) -> dict:
    """Evaluate; writes ``results.json`` (``video``: ``videos/``; ``picture``: ``plans.png``, the
    predicted tracks at successive plans of the first scene) into ``run_dir``."""
    cfg, factory, target, trained = prepare(cfg, overrides or ())
    run_dir.mkdir(parents=True, exist_ok=True)
    video_dir = str(run_dir / "videos") if cfg.video else None
    picture_path = str(run_dir / "plans.png") if picture else None
    result = {
        "status": "failed",
        "overrides": overrides or [],
        "choices": choices or {},
        "policy": target,
        "mask_embodiment": cfg.mask_embodiment,
        "trained": trained,
        "machine": machine(),
        "code": code_version(),  # the checkout that evaluated (its controller, its gates)
        # the committed protocol this evaluation belongs to; None: exploratory
        "protocol": check_protocol(cfg.split, cfg.protocol, code_version()),
    }
    if result["protocol"] is None and cfg.split != "dev":
        log.warning(f"exploratory evaluation on split={cfg.split} (no evaluate.protocol)")
    try:
        metrics = evaluate(cfg, factory, video_dir, picture_path)
        result.update(status="ok", metrics=metrics)
    except Exception:
        result["error"] = traceback.format_exc(limit=3)
        raise
    finally:
        write_record(run_dir, "eval", result)
    log.info(summary(cfg.task.name, metrics) + f"; results in {run_dir / 'results.json'}")
    return metrics
