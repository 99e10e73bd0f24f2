"""The one training loop for every policy (MT-π and the baselines).

A policy only needs ``compute_loss(batch, progress) -> {"total": loss, ...}`` (progress in
[0, 1] drives schedules such as DANN's) and, for validation, ``predict``. The trainer owns:
AdamW, cosine LR with linear warm-up (diffusers' schedule), gradient clipping, an EMA copy of the
weights, checkpoints every ``ckpt_every`` steps and at the end (EMA weights as ``state_dict``,
plus everything needed to resume bit-for-bit; ``keep_every``: a copy of every N-th step's kept
beside it), validation with the EMA weights, JSONL/wandb
metrics (with per-term gradient norms and a feature collapse alarm, ``diagnostics.py``) and a
progress bar. CUDA is used when present (``device=auto``).
"""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
import torch
from diffusers.optimization import get_cosine_schedule_with_warmup
from torch.utils.data import DataLoader
from tqdm import tqdm

from mtpi.core.checkpoint import (
    checkpoint_path,
    copy_checkpoint,
    kept_checkpoint_path,
    save_checkpoint,
)
from mtpi.core.errors import UserError
from mtpi.data.windows import keep_batch
from mtpi.training.config import TrainerConfig
from mtpi.training.diagnostics import FeatureAlarm, term_grad_norms
from mtpi.training.ema import EMA
from mtpi.training.loggers import RunLogger
from mtpi.training.rng import rng_state, set_rng_state


def pick_device(name: str) -> torch.device:
    """``trainer.device``: ``auto`` is CUDA when torch sees a GPU, else the CPU. Checked here,
    where training starts, not in the config (a Slurm sweep composes on a login node)."""
    if name == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    try:
        device = torch.device(name)
    except RuntimeError:
        raise UserError(f"trainer.device={name} is not a device: use auto, cpu or cuda") from None
    if device.type == "cuda" and not torch.cuda.is_available():
        raise UserError(
            f"trainer.device={name} but torch sees no CUDA device on this machine: use "
            "trainer.device=auto (or cpu), or run on a GPU machine"
        )
    return device


class Trainer:
    """Args:
    policy: the module to train (already holding its fitted normaliser / retargeter).
    dataset: a map-style dataset with ``__getitems__`` returning a stacked batch.
    sampler: a batch sampler with ``set_epoch(e)`` (e.g. ``MixedBatchSampler``).
    transform: batch -> batch on the device before the loss (augmentation).
    validate: EMA policy -> {name: value}, called every ``val_every`` steps and at the end.
    checkpoint_info: extra checkpoint keys (``policy_config``, ``task``, ``config``).
    """

    def __init__(
        self,
        policy: torch.nn.Module,
        dataset,
        sampler,
        cfg: TrainerConfig,
        out_dir: str | Path,
        logger: RunLogger,
        checkpoint_info: dict,
        transform: Callable[[dict], dict] | None = None,
        validate: Callable[[torch.nn.Module], dict] | None = None,
    ):
        self.cfg, self.out_dir, self.logger = cfg, Path(out_dir), logger
        self.device = pick_device(cfg.device)
        self.policy = policy.to(self.device)
        self.dataset, self.sampler = dataset, sampler
        self.transform, self.validate, self.info = transform, validate, checkpoint_info
        self.params = [p for p in self.policy.parameters() if p.requires_grad]
        self.optimizer = torch.optim.AdamW(
            self.params, lr=cfg.lr, weight_decay=cfg.weight_decay, foreach=True
        )
        self.scheduler = get_cosine_schedule_with_warmup(
            self.optimizer, min(cfg.warmup_steps, cfg.steps), cfg.steps
        )
        self.ema = EMA(self.policy, cfg.ema_power, cfg.ema_max_decay)
        self.step, self.epoch, self.batch_in_epoch = 0, 0, 0
        self.seed = getattr(sampler, "seed", 0)
        self.last_val: dict = {}
        self.last_row: dict = {}  # the last logged training row (losses, gradient norms, ...)
        self.alarm = FeatureAlarm(cfg.alarm_low, cfg.alarm_high, start_step=cfg.warmup_steps)

    @property
    def ckpt_path(self) -> Path:
        return checkpoint_path(self.out_dir)

    # ---- state -------------------------------------------------------------------------------
    def save(self, finished: bool = False) -> None:
        """Write ``checkpoints/last.safetensors``; at a step ``keep_every`` divides, a copy
        beside it as ``checkpoints/step_NNNNNN.safetensors``."""
        save_checkpoint(
            self.ckpt_path,
            {
                **self.info,
                "state_dict": self.ema.module.state_dict(),
                "finished": finished,
                "metrics": self.last_val,
                "train_state": {
                    "step": self.step,
                    "epoch": self.epoch,
                    "batch_in_epoch": self.batch_in_epoch,
                    "model": self.policy.state_dict(),
                    "optimizer": self.optimizer.state_dict(),
                    "scheduler": self.scheduler.state_dict(),
                    "ema": self.ema.state_dict(),
                    "alarm": self.alarm.state_dict(),
                    "last_row": self.last_row,
                    "rng": rng_state(),
                },
            },
        )
        if self._keeps(self.step):
            copy_checkpoint(self.ckpt_path, kept_checkpoint_path(self.out_dir, self.step))

    def _keeps(self, step: int) -> bool:
        return bool(self.cfg.keep_every) and step % self.cfg.keep_every == 0

    def load(self, ckpt: dict) -> None:
        st = ckpt["train_state"]
        self.policy.load_state_dict(st["model"])
        self.optimizer.load_state_dict(st["optimizer"])
        self.scheduler.load_state_dict(st["scheduler"])
        self.ema.load_state_dict(st["ema"])
        self.step, self.epoch, self.batch_in_epoch = st["step"], st["epoch"], st["batch_in_epoch"]
        self.last_val = ckpt.get("metrics", {})
        self.alarm.load_state_dict(st["alarm"])
        self.last_row = st["last_row"]
        set_rng_state(st["rng"])

    # ---- loop --------------------------------------------------------------------------------
    def _batches(self):
        """(epoch, batches consumed in it, batch on device, transformed) from the current data
        position on, forever. Each batch's augmentation uses a generator seeded by (seed,
        epoch, batch), so the stream is the same whether it runs here or in the prefetch thread,
        and after a resume."""
        epoch, start = self.epoch, self.batch_in_epoch
        while True:
            self.sampler.set_epoch(epoch)
            order = list(iter(self.sampler))[start:]
            loader = DataLoader(
                self.dataset,
                batch_sampler=order,
                collate_fn=keep_batch,
                num_workers=self.cfg.num_workers,
                pin_memory=self.device.type == "cuda",
                generator=torch.Generator(),  # never draws from the global RNG (exact resume)
            )
            for i, batch in enumerate(loader, start=start + 1):
                batch = {k: v.to(self.device, non_blocking=True) for k, v in batch.items()}
                if self.transform is not None:
                    g = torch.Generator(device=self.device)
                    g.manual_seed(
                        int(np.random.SeedSequence([self.seed, epoch, i]).generate_state(1)[0])
                    )
                    batch = self.transform(batch, generator=g)
                yield epoch, i, batch
            epoch, start = epoch + 1, 0

    def run_validation(self) -> dict:
        if self.validate is None:
            return {}
        was_training = self.ema.module.training
        self.ema.module.eval()
        metrics = self.validate(self.ema.module)
        self.ema.module.train(was_training)
        self.last_val = metrics
        self.logger.log(self.step, metrics)
        return metrics

    def fit(self) -> dict:
        """Train until ``cfg.steps``; returns the final validation metrics."""
        cfg = self.cfg
        self.policy.train()
        bar = tqdm(
            total=cfg.steps, initial=self.step, disable=not cfg.progress, desc="train", ncols=100
        )
        batches = self._batches()
        depth = cfg.prefetch if cfg.prefetch is not None else 2 * (self.device.type == "cuda")
        if depth:
            batches = Prefetcher(batches, depth=depth)
        try:
            self._loop(batches, bar)
        finally:
            if isinstance(batches, Prefetcher):
                batches.close()
            bar.close()
        metrics = self.run_validation()
        self.save(finished=True)
        return metrics

    def _loop(self, batches, bar) -> None:
        cfg = self.cfg
        t_data = t_step = 0.0
        n = 0
        while self.step < cfg.steps:
            t0 = time.perf_counter()
            self.epoch, self.batch_in_epoch, batch = next(batches)
            t1 = time.perf_counter()
            progress = self.step / cfg.steps
            losses = self.policy.compute_loss(batch, progress=progress)
            log_now = (self.step + 1) % cfg.log_every == 0 or self.step + 1 == cfg.steps
            probe = (
                term_grad_norms(self.policy, losses, progress)
                if log_now and cfg.probe_grads
                else {}
            )
            self.optimizer.zero_grad(set_to_none=True)
            losses["total"].backward()
            if cfg.grad_clip > 0:
                torch.nn.utils.clip_grad_norm_(self.params, cfg.grad_clip, foreach=True)
            self.optimizer.step()
            self.scheduler.step()
            self.ema.update()
            self.step += 1
            t2 = time.perf_counter()
            t_data, t_step, n = t_data + t1 - t0, t_step + t2 - t1, n + 1
            bar.update(1)
            if log_now:
                row = {f"train/{k}": v.item() for k, v in losses.items()}
                row.update({f"train/{k}": v for k, v in probe.items()})
                row["train/lr"] = self.scheduler.get_last_lr()[0]
                row["train/samples_per_s"] = n * len(batch["embodiment"]) / (t_data + t_step)
                row["train/data_fraction"] = t_data / (t_data + t_step)
                self.logger.log(self.step, row)
                self.alarm.check(self.step, row)
                self.last_row = row
                bar.set_postfix(loss=f"{row['train/total']:.4f}")
                t_data = t_step = 0.0
                n = 0
            if cfg.val_every and self.step % cfg.val_every == 0 and self.step < cfg.steps:
                self.run_validation()
            due = self.step % cfg.ckpt_every == 0 or self._keeps(self.step)
            if due and self.step < cfg.steps:  # the last step's: fit's, finished
                self.save()


class Prefetcher:
    """Runs a batch iterator in a background thread, ``depth`` batches ahead (torch kernels
    release the GIL, so gathering and augmenting overlap the training step)."""

    _END = object()

    def __init__(self, iterator, depth: int = 2):
        self.queue: queue.Queue = queue.Queue(maxsize=depth)
        self.stop = threading.Event()
        self.error: BaseException | None = None
        self.thread = threading.Thread(target=self._run, args=(iterator,), daemon=True)
        self.thread.start()

    def _run(self, iterator) -> None:
        try:
            for item in iterator:
                while not self.stop.is_set():
                    try:
                        self.queue.put(item, timeout=0.1)
                        break
                    except queue.Full:
                        continue
                if self.stop.is_set():
                    return
        except BaseException as e:  # handed to the consumer
            self.error = e
        self.queue.put(self._END)

    def __iter__(self):
        return self

    def __next__(self):
        item = self.queue.get()
        if item is self._END:
            raise self.error if self.error is not None else StopIteration
        return item

    def close(self) -> None:
        self.stop.set()
        while self.thread.is_alive():
            try:
                self.queue.get(timeout=0.1)
            except queue.Empty:
                pass
