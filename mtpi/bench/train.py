"""Benchmark: the real trainer against the bare model, side by side in one run.

    python -m mtpi.bench.train [--steps 60] [--rounds 2] [HYDRA OVERRIDES ...]

Default overrides: ``experiment=smoke`` (data from ``data/quickstart``; make it with
``python -m mtpi.run experiment=quickstart`` or ``bash .ci/run quickstart``). Pass e.g.
``data.image_size=128 encoder=resnet18`` to measure another configuration.

Trainer: ``Trainer.fit`` for ``--steps`` steps, wall clock (batch gathering from the in-memory
windows, augmentation, loss, backward, clipping, AdamW, LR schedule, EMA, logging, the final
checkpoint). Bare model: ``compute_loss`` + backward + AdamW step on batches already on the
device. Rounds alternate bare / trainer so machine noise hits both; the ratio is of the medians.
Both run after 10 untimed warm-up steps of the bare model.
"""

from __future__ import annotations

import copy
import dataclasses
import statistics
import tempfile
import time

import torch

from mtpi.core import paths
from mtpi.core.commands import command_parser

CONF = str(paths.CONF)


def bare_rate(policy, batches: list[dict], steps: int, lr: float) -> float:
    """Samples/s of compute_loss + backward + optimizer step on device-resident batches."""
    params = [p for p in policy.parameters() if p.requires_grad]
    opt = torch.optim.AdamW(params, lr=lr, foreach=True)  # as the trainer builds it
    policy.train()
    t0 = time.perf_counter()
    for i in range(steps):
        loss = policy.compute_loss(batches[i % len(batches)], progress=i / steps)["total"]
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
    if next(policy.parameters()).is_cuda:
        torch.cuda.synchronize()
    return steps * len(next(iter(batches[0].values()))) / (time.perf_counter() - t0)


def main(argv: list[str] | None = None) -> None:
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from mtpi.config import register
    from mtpi.data.augment import augment
    from mtpi.training import pipeline

    ap = command_parser(__doc__)
    ap.add_argument("--steps", type=int, default=60)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("overrides", nargs="*")
    args = ap.parse_args(argv)
    register()
    tmp = tempfile.mkdtemp(prefix="mtpi_bench_train_")
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        cfg = compose(
            "train",
            overrides=[
                "experiment=smoke",
                "trainer.progress=false",
                "trainer.val_every=0",
                "data.val_demos=0",  # throughput only: every stored episode trains
                f"trainer.ckpt_every={args.steps}",  # one checkpoint, at the end (not timed)
                f"trainer.log_every={args.steps}",
                f"trainer.steps={args.steps}",
                "retarget.epochs=5",
                *args.overrides,
                f"out={tmp}",
            ],
        )
    c = OmegaConf.to_object(cfg)
    first = pipeline.setup(c, None).trainer
    first.logger.close()
    initial = copy.deepcopy(first.policy.state_dict())
    aug = c.data.augment
    first.sampler.set_epoch(0)
    order = list(iter(first.sampler))[:8]
    batches = [
        augment({k: v.to(first.device) for k, v in first.dataset.__getitems__(b).items()}, aug)
        for b in order
    ]
    print(
        f"bench.train: {c.policy['encoder']['_target_'].split('.')[-1]} encoder, "
        f"{c.data.image_size} px, batch {c.trainer.batch_size}, {args.steps} steps "
        f"per measure, device {first.device}, torch threads {torch.get_num_threads()}"
    )
    # untimed warm-up: the first steps of a process pay one-time costs (oneDNN primitives, the
    # allocator) that made round 0's bare figure the lowest and the ratio above 1
    first.policy.load_state_dict(initial)
    bare_rate(first.policy, batches, 10, c.trainer.lr)
    bare, full = [], []
    for r in range(args.rounds):
        first.policy.load_state_dict(initial)
        bare.append(bare_rate(first.policy, batches, args.steps, c.trainer.lr))
        run = pipeline.setup(dataclasses.replace(c, out=f"{tmp}/round{r}"), None).trainer
        run.validate = None  # validation is not part of the training throughput
        t0 = time.perf_counter()
        run.fit()
        full.append(args.steps * c.trainer.batch_size / (time.perf_counter() - t0))
        run.logger.close()
        print(f"  round {r}: bare model {bare[-1]:.0f} samples/s, trainer {full[-1]:.0f} samples/s")
    b, f = statistics.median(bare), statistics.median(full)
    print(
        f"bare model {b:.0f} samples/s | trainer {f:.0f} samples/s | ratio {f / b:.2f} (goal >= 0.85)"
    )


if __name__ == "__main__":
    main()
