"""Wire a training run from its config: run directory, datasets, retargeter, policy, trainer.

    run = train(cfg)      # cfg: a composed train config (conf/train.yaml), checked as TrainConfig

Data: per embodiment, a seeded random subset of episodes (``data.robot_demos`` /
``data.human_demos``), split by episode into train / val; windows of both views. The retargeter
(``retarget=on``) is trained on the human training keypoints, frozen and stored in the policy.
The normaliser is fitted on the training offsets of both embodiments. Writes into ``cfg.out``:
``checkpoints/last.safetensors``, ``metrics.jsonl`` and ``results.json``.
"""

from __future__ import annotations

import dataclasses
import logging
import random
import shutil
import time
import traceback
from collections import Counter, defaultdict
from functools import partial
from pathlib import Path

import numpy as np
import torch
from omegaconf import DictConfig

from mtpi.core.checkpoint import (
    checkpoint_path,
    legacy_checkpoint_path,
    read_checkpoint,
    upgrade_hint,
)
from mtpi.core.errors import UserError
from mtpi.core.provenance import code_version, cpu_info, package_versions
from mtpi.core.records import read_record, write_record
from mtpi.core.typed import typed
from mtpi.data.action_windows import ActionWindowDataset
from mtpi.data.augment import augment
from mtpi.data.config import episodes_needed
from mtpi.data.store import EpisodeStore, StoreError
from mtpi.data.windows import (
    MixedBatchSampler,
    MixedWindows,
    WindowDataset,
    split_demos,
)
from mtpi.models.retargeter import spacing, train_retargeter
from mtpi.policies.learned import LearnedPolicy
from mtpi.policies.registry import check_arguments, instantiate_policy
from mtpi.training.config import TrainConfig
from mtpi.training.domain_probe import domain_probe, keypoint_probe
from mtpi.training.loggers import RunLogger
from mtpi.training.trainer import Trainer, pick_device
from mtpi.training.validation import validate_actions, validate_tracks

# config sections that must match for resume=true to continue a run
RESUME_KEYS = ("task", "policy", "data", "retarget", "loss", "seed")

log = logging.getLogger(__name__)


def seed_everything(seed: int) -> None:
    random.seed(seed)
    np.random.seed(seed)  # noqa: NPY002 (libraries that draw from the global state)
    torch.manual_seed(seed)


def prepare_run_dir(cfg: TrainConfig) -> dict | None:
    """Check ``cfg.out`` against resume / overwrite; return the checkpoint to resume, if any."""
    out = Path(cfg.out)
    if out.exists() and not out.is_dir():
        raise UserError(f"out={out} is a file; give a directory for the run")
    ckpt_path, legacy = checkpoint_path(out), legacy_checkpoint_path(out)
    if not ckpt_path.exists() and not legacy.exists():
        return None
    if cfg.overwrite:
        shutil.rmtree(ckpt_path.parent)
        for name in ("metrics.jsonl", "results.json", "wandb_id"):
            (out / name).unlink(missing_ok=True)
        return None
    if not ckpt_path.exists():
        raise UserError(
            f"{out} holds a checkpoint of mtpi 0.1 ({legacy}); {upgrade_hint(legacy)} to resume "
            "it, or pass overwrite=true to replace it"
        )
    ckpt = read_checkpoint(ckpt_path)
    step, total = ckpt["train_state"]["step"], ckpt["config"]["trainer"]["steps"]
    if not cfg.resume:
        state = "a finished run" if ckpt["finished"] else f"an unfinished run (step {step}/{total})"
        hint = "" if ckpt["finished"] else "pass resume=true to continue it, "
        raise UserError(
            f"{out} holds {state}; {hint}pass overwrite=true to replace it, or choose another out="
        )
    record = config_record(cfg)
    changed = [k for k in RESUME_KEYS if ckpt["config"].get(k) != record.get(k)]
    if changed:
        raise UserError(
            f"resume=true but the config differs from the run in {out} in: {', '.join(changed)}; "
            "resume with the same settings or start a new run"
        )
    return ckpt


def config_record(cfg: TrainConfig) -> dict:
    """The config as plain data, as the checkpoint and the logger keep it."""
    return dataclasses.asdict(cfg)


def track_windows(policy, store: EpisodeStore, episodes: list[int], cfg: TrainConfig, **kw):
    """Track windows of every view (short keypoint gaps filled with ``data.fill_gaps``)."""
    return WindowDataset(store, episodes, fill_gaps=cfg.data.fill_gaps, **kw)


def action_windows(policy, store: EpisodeStore, episodes: list[int], cfg: TrainConfig, **kw):
    """Action windows of the policy's cameras with its observation horizon."""
    return ActionWindowDataset(
        store, episodes, cameras=policy.cameras, obs_horizon=policy.spec.obs_horizon, **kw
    )


# what a policy of each kind of prediction (``PolicySpec.predicts``) trains on and is
# validated with
SAMPLES = {
    "tracks": (track_windows, validate_tracks),
    "actions": (action_windows, validate_actions),
}


def make_windows(policy, store: EpisodeStore, episodes: list[int], cfg: TrainConfig):
    """The samples the policy's spec asks for (from a store opened and checked once)."""
    windows, _ = SAMPLES[policy.spec.predicts]
    d = cfg.data
    kw = dict(horizon=d.horizon, image_size=d.image_size, mask_embodiment=d.mask_embodiment)
    return windows(policy, store, episodes, cfg, **kw)


def scene_counts(store: EpisodeStore, episodes: list[int]) -> dict[str, dict[str, int]]:
    """How many of ``episodes`` had each categorical scene option the task drew for them (its
    ``task_info`` values that are strings): the drawer's ``{"direction": {"left": 47, "right":
    53}}``; ``{}`` for a task that draws none (positions and angles are not counted)."""
    counts: defaultdict[str, Counter] = defaultdict(Counter)
    for index in episodes:
        for key, value in store.read_attrs(index).task_info.items():
            if isinstance(value, str):
                counts[key][value] += 1
    return {key: dict(sorted(c.items())) for key, c in sorted(counts.items())}


def load_windows(
    cfg: TrainConfig, embodiment: str, policy
) -> tuple[WindowDataset | None, WindowDataset | None, dict]:
    """(train, val, info) windows of one embodiment's store, or (None, None, {}) without a path."""
    data = cfg.data
    path = getattr(data, f"{embodiment}_path")
    if path is None:
        return None, None, {}
    want = getattr(data, f"{embodiment}_demos")
    if want == 0:  # e.g. the robot-only column of a data-scaling sweep (the store may not exist)
        return None, None, {"train_episodes": [], "val_episodes": [], "train_windows": 0}
    try:
        store = EpisodeStore.open(path)
    except StoreError as e:
        raise UserError(str(e)) from e
    if store.embodiment != embodiment:
        raise UserError(f"data.{embodiment}_path={path} holds {store.embodiment} episodes")
    if store.task != cfg.task.name:
        raise UserError(
            f"data.{embodiment}_path={path} holds task {store.task!r}, not {cfg.task.name!r}"
        )
    available = store.episode_indices()
    need = episodes_needed(want, data.val_demos)
    if need > len(available):
        raise UserError(
            f"data.{embodiment}_demos={want} with data.val_demos={data.val_demos} needs {need} "
            f"episodes but {path} holds {len(available)}; collect more "
            f"(python -m mtpi.collect ... num_episodes={need}) or ask for fewer"
        )
    train_eps, val_eps = split_demos(available, want, data.val_demos, cfg.seed)
    train, val = (
        make_windows(policy, store, train_eps, cfg),
        make_windows(policy, store, val_eps, cfg),
    )
    if len(train) == 0:
        raise UserError(f"no training windows in {path} (episodes {train_eps})")
    info = {"store": str(path), "train_episodes": train_eps, "val_episodes": val_eps}
    info["train_windows"] = len(train)
    info["scenes"] = scene_counts(store, train_eps)
    attrs = store.read_attrs(train_eps[0])
    info["fps"] = attrs.fps  # stored frames per second: one predicted step is one frame
    if embodiment == "robot":  # the calibrated views trained on (human video has none)
        info["views"] = attrs.cameras
        info["revision"] = attrs.revision  # and the scene's revision
    else:  # the hand joints its keypoints are (the anchor first; core/schema.py)
        info["hand_subset"] = list(attrs.hand_subset)
        info["style"] = attrs.style.get("name", "not recorded")  # the demonstrator's execution
    if isinstance(train, WindowDataset):  # keypoint-frames filled in (data.fill_gaps)
        info["filled_keypoints"] = train.filled_keypoints
    return train, val, info


def fit_retargeter(
    cfg: TrainConfig, human: WindowDataset | None, robot: WindowDataset | None, model
):
    """Train ``model`` (a KeypointRetargeter) on the human training keypoints; report metrics."""
    human_kp = np.concatenate(human.keypoints)
    episodes = np.repeat(human.seq_episode, human.seq_len)
    model, metrics = train_retargeter(human_kp, episodes, cfg.retarget, model, seed=cfg.seed)
    if robot is not None:  # how far robot keypoint spacing moves towards the human spacing
        kp = np.concatenate(robot.keypoints)
        kp = kp[np.isfinite(kp).all(axis=(1, 2))]
        with torch.no_grad():
            moved = model(torch.from_numpy(kp)).numpy()
        human_spacing = np.nanmean(
            spacing(human_kp[np.isfinite(human_kp).all(axis=(1, 2))]), axis=0
        )
        metrics["robot_spacing_gap_px"] = float(np.abs(spacing(kp).mean(0) - human_spacing).mean())
        metrics["retargeted_spacing_gap_px"] = float(
            np.abs(spacing(moved).mean(0) - human_spacing).mean()
        )
    return metrics


def prepare_retargeter(c: TrainConfig, model, human, robot, ckpt: dict | None) -> dict:
    """Train the policy's retargeter on the human training keypoints (fresh runs; a resumed run
    has its weights from the checkpoint) and freeze it; returns its metrics."""
    if ckpt is not None:
        return ckpt.get("retargeter_metrics")
    if human is None:
        if c.data.human_path is None:
            raise UserError(
                "retarget=on needs human demos (data.human_path=...); or use retarget=off"
            )
        log.info("no human demos kept (data.human_demos=0): the retargeter stays the identity")
        return {"skipped": "no human training data"}
    model.requires_grad_(True)
    metrics = fit_retargeter(c, human, robot, model)
    model.freeze()
    return metrics


def build_policy(cfg: TrainConfig):
    """The policy config (with the retargeter's node when ``retarget=on``) and the policy."""
    policy_cfg = dict(cfg.policy)
    if cfg.retarget.enabled:
        policy_cfg["retargeter"] = cfg.retarget.model
    check_arguments(policy_cfg)
    policy = instantiate_policy(policy_cfg)
    if not isinstance(policy, LearnedPolicy):
        raise UserError(
            f"{type(policy).__name__} has nothing to train: evaluate it directly "
            f"(python -m mtpi.eval policy=..., e.g. policy=oracle)"
        )
    return policy_cfg, policy


def check_learns_from(c: TrainConfig, policy) -> None:
    """Demos of an embodiment the policy cannot learn from are a config error."""
    for emb in ("robot", "human"):
        asked = getattr(c.data, f"{emb}_path") is not None and getattr(c.data, f"{emb}_demos") != 0
        if asked and emb not in policy.spec.learns_from:
            raise UserError(
                f"{type(policy).__name__} cannot learn from {emb} demos (it learns from "
                f"{' and '.join(policy.spec.learns_from) or 'none'}); set data.{emb}_demos=0"
            )


@dataclasses.dataclass
class Data:
    """The train / val windows of both embodiments (None: none kept), their ``info`` and the
    stores' frame rate (one predicted step is one frame of both)."""

    train: dict[str, WindowDataset | None]
    val: dict[str, WindowDataset | None]
    info: dict[str, dict]
    fps: float | None


def frame_rate(info: dict[str, dict]) -> float | None:
    """The frame rate the stores share (None: no store); stores of two rates fail."""
    rates = {emb: i["fps"] for emb, i in info.items() if "fps" in i}
    if len(set(rates.values())) > 1:
        raise UserError(
            f"the stores were recorded at different frame rates ({rates} fps): one predicted "
            "step must be one frame of both; collect them with the same record.frame_skip"
        )
    return next(iter(rates.values()), None)


def load_data(c: TrainConfig, policy) -> Data:
    """The windows of both stores; a config with neither, or stores of two frame rates, fails."""
    loaded = {emb: load_windows(c, emb, policy) for emb in ("robot", "human")}
    train, val, info = ({emb: part[i] for emb, part in loaded.items()} for i in range(3))
    if train["robot"] is None and train["human"] is None:
        raise UserError("no data: give data.robot_path=... and/or data.human_path=...")
    return Data(train, val, info, frame_rate(info))


def fit_normaliser(policy, data: Data) -> None:
    """The policy's normaliser, on the training offsets of both embodiments."""
    parts = [d.normaliser_data() for d in data.train.values() if d is not None]
    policy.fit_normaliser(**{k: np.concatenate([d[k] for d in parts]) for k in parts[0]})


def validators(c: TrainConfig, policy, data: Data):
    """``(probe, validate)``: the domain probe of a policy's features and the validation of
    both embodiments' held-out windows (with the probe), as the trainer calls them."""
    n_val, robot_val, human_val = c.data.val_samples, data.val["robot"], data.val["human"]
    _, validate_one = SAMPLES[policy.spec.predicts]

    def probe(p) -> dict:
        """Balanced accuracy of a linear probe telling human from robot features (0.5 = chance)."""
        if not p.embeds_images:
            return {}
        m = domain_probe(p, robot_val, human_val, n_val, seed=c.seed)
        return {"val/domain_probe_acc": m["balanced_acc"]} if "balanced_acc" in m else {}

    def validate(p) -> dict:
        metrics = {}
        for emb, ds in data.val.items():
            if ds is not None and len(ds):
                m = validate_one(p, ds, n_val, seed=c.seed)
                metrics.update({f"val/{emb}/{k}": v for k, v in m.items()})
        return {**metrics, **probe(p)}

    return probe, validate


@dataclasses.dataclass
class Setup:
    """What ``setup`` built: the trainer and the figures ``results.json`` keeps of it."""

    trainer: Trainer
    data: dict  # per embodiment: its split and what its store holds
    retargeter: dict | None  # its metrics (None: retarget=off)
    domain_probe_init: float | None  # the domain gap of the initialised features
    keypoint_probe: dict | None  # does the keypoint condition give the embodiment away?

    def record(self) -> dict:
        """The fields of ``results.json`` (``keypoint_probe`` for a policy that embeds images)."""
        probe = {} if self.keypoint_probe is None else {"keypoint_probe": self.keypoint_probe}
        return {
            "data": self.data,
            "retargeter": self.retargeter,
            "domain_probe_init": self.domain_probe_init,
            **probe,
        }


def initial_probes(c: TrainConfig, policy, data: Data, probe, ckpt: dict | None) -> tuple:
    """``(domain_probe_init, keypoint_probe)``: the domain gap of the initialised features (a
    resumed run: its checkpoint's), for "before vs after", and whether the keypoint condition
    gives the embodiment away (None: a policy that does not embed images)."""
    if ckpt is None:
        init = probe(policy).get("val/domain_probe_acc")
    else:
        init = ckpt.get("domain_probe_init")
    if not policy.embeds_images:
        return init, None
    robot, human = data.val["robot"], data.val["human"]
    return init, keypoint_probe(policy, robot, human, c.data.val_samples, c.seed)


def mixed_batches(c: TrainConfig, data: Data) -> tuple[MixedWindows, MixedBatchSampler]:
    """Both embodiments' training windows as one dataset, and its batches' sampler."""
    dataset = MixedWindows(data.train["robot"], data.train["human"])
    sampler = MixedBatchSampler(
        dataset.n_robot, dataset.n_human, c.trainer.batch_size, c.data.human_fraction, c.seed
    )
    return dataset, sampler


def make_trainer(c: TrainConfig, built: tuple, data: Data, batches, validate, ckpt, **info):
    """The trainer of ``batches`` (``mixed_batches``), its logger and what its checkpoint keeps
    (``info``: the retargeter's metrics and the initial domain probe); resumed from ``ckpt``."""
    (policy_cfg, policy), (dataset, sampler) = built, batches
    record, out = config_record(c), Path(c.out)
    trainer = Trainer(
        policy,
        dataset,
        sampler,
        c.trainer,
        out,
        RunLogger(out, c.logger, record, resume=ckpt is not None),
        checkpoint_info={
            "policy_config": policy_cfg,
            "task": c.task.name,
            "config": record,
            **info,
            "cameras": data.info["robot"].get("views"),  # evaluation checks its views against them
            "revision": data.info["robot"].get("revision"),  # and the task's scene revision
            "fps": data.fps,  # and its control rate against this
        },
        transform=partial(augment, cfg=c.data.augment),
        validate=validate,
    )
    if ckpt is not None:
        trainer.load(ckpt)
        log.info(f"{out}: resuming at step {trainer.step}/{c.trainer.steps}")
    return trainer


def setup(c: TrainConfig, ckpt: dict | None, built: tuple | None = None) -> Setup:
    """Datasets, retargeter, policy, normaliser and the trainer of a checked config ``c``; loads
    ``ckpt`` when resuming. ``built``: ``build_policy(c)`` after seeding, as ``train`` does
    before it reads or writes anything (None: seeded and built here)."""
    if built is None:
        seed_everything(c.seed)
        built = build_policy(c)
    policy = built[1]
    check_learns_from(c, policy)
    data = load_data(c, policy)
    retargeter = None  # retarget=off
    if getattr(policy, "retargeter", None) is not None:
        human, robot = data.train["human"], data.train["robot"]
        retargeter = prepare_retargeter(c, policy.retargeter, human, robot, ckpt)
    if ckpt is None:
        fit_normaliser(policy, data)
    batches = mixed_batches(c, data)
    probe, validate = validators(c, policy, data)
    probe_init, keypoints = initial_probes(c, policy, data, probe, ckpt)
    trainer = make_trainer(
        c, built, data, batches, validate, ckpt,
        retargeter_metrics=retargeter, domain_probe_init=probe_init,
    )  # fmt: skip
    return Setup(trainer, data.info, retargeter, probe_init, keypoints)


def diagnostics(run: Setup) -> dict:
    """What a sweep reader needs to trust an alignment result: the last logged training row's
    losses, per-term encoder gradient norms and feature std, the collapse alarms, the domain
    probe before training vs at the end, and the keypoint probe."""
    trainer = run.trainer
    row = {k.removeprefix("train/"): v for k, v in trainer.last_row.items()}
    return {
        "last_train_row": row,
        "feature_std_median": trainer.alarm.median,
        "alarms": trainer.alarm.messages,
        "domain_probe_init": run.domain_probe_init,
        "domain_probe_final": trainer.last_val.get("val/domain_probe_acc"),
        "keypoint_probe": (run.keypoint_probe or {}).get("balanced_acc"),
    }


def train(
    cfg: DictConfig | TrainConfig,
    overrides: list[str] | None = None,
    choices: dict[str, str] | None = None,
) -> dict:
    """Run (or resume) one training run; returns the dict written to ``results.json``.

    ``cfg``: a composed config (checked here) or a ``TrainConfig`` / ``RunConfig`` already."""
    c = cfg if isinstance(cfg, TrainConfig) else typed(cfg)  # checked before any data is read
    pick_device(c.trainer.device)  # so is the device
    seed_everything(c.seed)
    policy_cfg, policy = build_policy(c)  # a config the policy cannot take fails here
    out = Path(c.out)
    ckpt = prepare_run_dir(c)
    if ckpt is not None and ckpt["finished"]:
        log.info(f"{out}: run already finished; nothing to do (overwrite=true trains again)")
        return read_record(out / "results.json")
    out.mkdir(parents=True, exist_ok=True)
    result = {
        "status": "failed",
        "overrides": overrides or [],
        "choices": choices or {},
        "task": c.task.name,
        # the step a resumed run continued from (None: a fresh run)
        "resumed_from_step": int(ckpt["train_state"]["step"]) if ckpt is not None else None,
    }
    trainer = None
    t_start = time.time()
    try:
        run = setup(c, ckpt, (policy_cfg, policy))
        trainer = run.trainer
        result.update(run.record())
        write_record(out, "train", {**result, "status": "running"})
        metrics = trainer.fit()
        result.update(
            status="ok",
            metrics=metrics,
            steps=trainer.step,
            checkpoint=str(trainer.ckpt_path),
            device=str(trainer.device),
            torch_threads=torch.get_num_threads(),
            # the same config and seed give the same run on one machine, not across CPUs
            # (kernels differ by instruction set): what a non-reproduction should check first
            torch_version=torch.__version__,
            cpu_capability=torch.backends.cpu.get_cpu_capability(),
            cpu=cpu_info(),
            versions=package_versions(),
            code=code_version(),
            wall_s=round(time.time() - t_start, 1),
            diagnostics=diagnostics(run),
        )
        return result
    except KeyboardInterrupt:
        result["status"] = "interrupted"
        raise
    except Exception:
        result["error"] = traceback.format_exc(limit=3)
        raise
    finally:
        if trainer is not None:
            trainer.logger.close()
        write_record(out, "train", result)
