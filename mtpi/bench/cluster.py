"""Estimate: the paper-sized heatmap (``sweeps/heatmap.yaml``, one GPU per job on a Slurm
cluster) from what the CPU campaign's records measured. An estimate, not a measurement: no GPU
ran it.

    python -m mtpi.bench.cluster analysis/results/heatmap_cpu [--sweep heatmap] \\
        [--tflops 10 30 100] [--out analysis/results/cluster_estimate] \\
        [--page docs/results/cluster_estimate.md]

Per method (MT-π, DP, ACT), for the CPU record's preset and the paper sweep's:
- **Counted**: training FLOPs per sample (forward + backward of ``compute_loss``, counted by
  ``torch.utils.flop_counter`` on a batch of the configured shapes) and inference FLOPs per
  control cycle (what the evaluator asks of the policy per plan).
- **Measured (the record)**: the CPU campaign's training samples/s and, per episode, its plan
  cycles and seconds of simulation, rendering, geometry and control (``seconds`` in each
  episode's record).
- **Checked**: the CPU's achieved rate, counted FLOPs x measured samples/s, per method: if the
  three methods' rates agree, FLOPs are a fair measure of their training cost.
- **Assumed**: the GPU's sustained rate on these small models, ``--tflops`` (a table per rate).
Training hours per job = steps x batch x FLOPs per sample / rate. Evaluation = the record's
CPU seconds per episode outside the policy (the simulator and renderer run on the job's CPU
cores on a cluster too: the same 128 px cameras), shared by the sweep's ``evaluate.workers``,
+ cycles x inference FLOPs / rate (a lower bound: one cycle's few-sample denoising steps are
bound by kernel launches more than by FLOPs), for the sweep's episodes. Jobs per method: the sweep's grid less the jobs it skips
(``experiment.skip_reason``). The stores are the CPU campaign's (the same cameras and counts):
collected once, not per job.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import math
from pathlib import Path

import pandas as pd

from mtpi.core import paths
from mtpi.core.commands import bad_input_exits, command_parser
from mtpi.core.errors import UserError

SWEEPS = paths.REPO / "sweeps"
COUNT_BATCH = 8  # samples the training FLOPs are counted on (they scale with the batch)
CPU_SECONDS = (
    "sim_s",
    "render_s",
    "geometry_s",
    "control_s",
)  # an episode's time outside the policy
TFLOPS = (10.0, 30.0, 100.0)


@dataclasses.dataclass(frozen=True)
class Preset:
    """One method's training and evaluation sizes, and its counted FLOPs."""

    experiment: str
    policy: str  # its class (``_target_``): what pairs a CPU preset with its paper one
    steps: int
    batch_size: int
    image_size: int
    episodes: int  # evaluation scenes per job
    eval_workers: int  # evaluation processes side by side (each its simulator and renderer)
    train_flops: float  # per training sample, forward + backward
    infer_flops: float  # per control cycle


def _compose(sweep: str, overrides: list[str], hydra: bool = False):
    from hydra import compose, initialize_config_dir

    from mtpi.config import register

    register()
    search = [f"hydra.searchpath=[file://{paths.CONF}]"]
    with initialize_config_dir(str(SWEEPS), version_base="1.3"):
        return compose(sweep, overrides=search + overrides, return_hydra_config=hydra)


def compose_job(sweep: str, overrides: list[str]):
    """The typed config of one job of ``sweeps/SWEEP.yaml`` with ``overrides``."""
    from omegaconf import OmegaConf

    outside_a_run = [  # what a sweep's run names from Hydra's runtime, which compose lacks
        "out=/tmp/mtpi-cluster-estimate", "logger.group=estimate", "logger.run_name=estimate",
        "logger.tags=[estimate]",
    ]  # fmt: skip
    return OmegaConf.to_object(_compose(sweep, [*overrides, *outside_a_run]))


def sweep_grid(sweep: str) -> dict[str, list[str]]:
    """``sweeps/SWEEP.yaml``'s parameters, key -> its values in order."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    cfg = _compose(sweep, [], hydra=True)
    parser = OverridesParser.create()
    grid = {}
    for key, value in cfg.hydra.sweeper.params.items():
        o = parser.parse_override(f"{key}={value}")
        grid[key] = list(o.sweep_string_iterator()) if o.is_sweep_override() else [str(value)]
    return grid


def training_flops(policy, cfg) -> float:
    """Training FLOPs per sample of ``policy`` (forward + backward of its loss) at ``cfg``'s
    image size and horizon."""
    from torch.utils.flop_counter import FlopCounterMode

    from mtpi.training.shapes import example_batch

    batch = example_batch(policy, COUNT_BATCH, cfg.data.image_size, cfg.data.horizon)
    policy.train().requires_grad_(True)
    with FlopCounterMode(display=False) as counted:
        policy.compute_loss(batch, progress=0.5)["total"].backward()
    return counted.get_total_flops() / COUNT_BATCH


def inference_flops(policy, cfg) -> float:
    """FLOPs of one control cycle's prediction by ``policy`` (``shapes.example_inference``)."""
    from torch.utils.flop_counter import FlopCounterMode

    from mtpi.training.shapes import example_inference

    policy.eval().requires_grad_(False)  # (the counter's module hooks fail on no-grad parameters)
    infer = example_inference(policy, cfg.data.image_size)
    with FlopCounterMode(display=False) as counted:
        infer()
    return float(counted.get_total_flops())


def preset(sweep: str, overrides: list[str]) -> Preset:
    """A method's sizes in ``sweep`` (its job at ``overrides``) and its counted FLOPs."""
    import torch

    from mtpi.training.pipeline import build_policy

    cfg = compose_job(sweep, overrides)
    torch.manual_seed(0)
    _, policy = build_policy(cfg)
    train, infer = training_flops(policy, cfg), inference_flops(policy, cfg)
    experiment = next(o.split("=", 1)[1] for o in overrides if o.startswith("experiment="))
    return Preset(
        experiment=experiment,
        policy=cfg.policy["_target_"],
        steps=cfg.trainer.steps,
        batch_size=cfg.trainer.batch_size,
        image_size=cfg.data.image_size,
        episodes=cfg.evaluate.num_episodes,
        eval_workers=cfg.evaluate.workers,
        train_flops=train,
        infer_flops=infer,
    )


def trainings(sweep: str, grid: dict[str, list[str]]) -> dict[str, int]:
    """Trainings per experiment in ``sweep``'s grid: every job less those it skips
    (``experiment.skip_reason``, which reads the policy and the job's human demos)."""
    from mtpi.experiment import skip_reason

    human = "data.human_demos"
    configs = {e: compose_job(sweep, [f"experiment={e}"]) for e in grid["experiment"]}
    counts = dict.fromkeys(grid["experiment"], 0)
    for values in itertools.product(*grid.values()):
        job = dict(zip(grid, values, strict=True))
        cfg = configs[job["experiment"]]
        if human in job:
            cfg = dataclasses.replace(
                cfg, data=dataclasses.replace(cfg.data, human_demos=int(job[human]))
            )
        overrides = [f"{k}={v}" for k, v in job.items()]
        counts[job["experiment"]] += skip_reason(cfg, overrides, grid) is None
    return counts


def measured(record: Path) -> pd.DataFrame:
    """Per method of the CPU record's finished jobs: its experiment, jobs, median samples/s,
    mean cycles per episode and mean CPU seconds per episode outside the policy."""
    from mtpi.analysis.sweep import load_sweep

    episodes = load_sweep(record, episodes=True)
    ok = episodes[episodes["status"] == "ok"].copy()
    if ok.empty:
        raise UserError(f"{record} has no finished job to measure from")
    missing = [c for c in ("cycles", *CPU_SECONDS) if c not in ok]
    if missing:
        raise UserError(f"{record}'s episodes record no {', '.join(missing)}: evaluate again")
    ok["outside_policy_s"] = ok[list(CPU_SECONDS)].sum(axis=1)
    return ok.groupby("method").agg(
        experiment=("experiment", "first"),
        jobs=("job", "nunique"),
        samples_per_s=("samples_per_s", "median"),
        cycles=("cycles", "mean"),
        policy_s=("policy_s", "mean"),
        outside_policy_s=("outside_policy_s", "mean"),
        episodes_measured=("episode", "size"),
        job_wall_h=("wall_total_s", lambda s: s.median() / 3600),  # each row: its job's
    )


def estimate(record: Path, sweep: str, tflops: tuple[float, ...]) -> dict:
    """The estimate's inputs and results (JSON-ready): per method its CPU and paper presets,
    what the record measured, and per assumed rate the hours of one job and of all."""
    cpu = measured(record)
    grid = sweep_grid(sweep)
    jobs = trainings(sweep, grid)
    fixed = [f"{k}={v[0]}" for k, v in grid.items() if k not in ("experiment", "seed")]
    paper = {e: preset(sweep, [f"experiment={e}", *fixed]) for e in grid["experiment"]}
    rows = []
    for method, m in cpu.iterrows():
        small = preset(sweep, [f"experiment={m['experiment']}", *fixed])
        big = next(p for p in paper.values() if p.policy == small.policy)
        rows.append({
            "method": method,
            "cpu": dataclasses.asdict(small),
            "paper": dataclasses.asdict(big),
            "paper_trainings": jobs[big.experiment],
            "measured": {k: (None if pd.isna(v) else float(v)) for k, v in m.items()
                         if k != "experiment"},
            "cpu_tflops": small.train_flops * m["samples_per_s"] / 1e12,
        })  # fmt: skip
    for row in rows:
        big, m = row["paper"], row["measured"]
        row["per_rate"] = {}
        for rate in tflops:
            train_h = big["steps"] * big["batch_size"] * big["train_flops"] / (rate * 1e12) / 3600
            policy_h = big["episodes"] * m["cycles"] * big["infer_flops"] / (rate * 1e12) / 3600
            cpu_h = big["episodes"] * m["outside_policy_s"] / 3600
            job_h = train_h + policy_h + cpu_h / big["eval_workers"]  # stages one after another
            row["per_rate"][str(rate)] = {
                "train_gpu_h": train_h,
                "eval_gpu_h": policy_h,
                "eval_cpu_core_h": cpu_h,
                "job_h": job_h,
                "all_jobs_gpu_h": row["paper_trainings"] * job_h,
            }
    return {"record": str(record), "sweep": sweep, "tflops": list(tflops), "methods": rows}


def _h(x: float) -> str:
    return "< 0.01" if x < 0.005 else f"{x:.2f}" if x < 10 else f"{x:.0f}"


def markdown(est: dict) -> str:
    """The estimate as a page: the counted and measured inputs, then a table per rate."""
    rows = est["methods"]
    lines = [
        f"# Estimate: the paper-sized heatmap (`sweeps/{est['sweep']}.yaml`) on a GPU cluster",
        "",
        "An **estimate**, not a measurement: no GPU ran these jobs. FLOPs are counted "
        "(`torch.utils.flop_counter`), the simulator's and renderer's seconds and the CPU's "
        f"samples/s are measured in the CPU campaign's record (`{est['record']}`), and the GPU's "
        "sustained rate on these small models is **assumed** (a table per rate). A job's "
        "stages run one after the other and it holds its GPU throughout; the simulator and "
        "renderer run on its CPU cores (`evaluate.workers` of them side by side). The policy's "
        "inference time is FLOPs / rate, a lower bound (a cycle's denoising steps on a few "
        "samples are bound by kernel launches); it is small beside the simulator either way.",
        "",
        "| method | preset | steps x batch | image px | training GFLOPs / sample | "
        "inference GFLOPs / cycle |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        for side in ("cpu", "paper"):
            p = r[side]
            lines.append(
                f"| {r['method']} | {p['experiment']} | {p['steps']} x {p['batch_size']} | "
                f"{p['image_size']} | {p['train_flops'] / 1e9:.2f} | {p['infer_flops'] / 1e9:.2f} |"
            )
    lines += [
        "",
        "The FLOP model checked on the CPU: counted FLOPs x the record's measured training "
        "samples/s (median per job, two jobs side by side at a core each) = the rate the CPU "
        "achieved per method. Similar rates across methods mean FLOPs rank their cost. The "
        "last column: the median wall time of one CPU job (training and evaluation, "
        "`wall_s` of its record).",
        "",
        "| method | jobs measured | samples/s | achieved GFLOP/s | cycles / episode | "
        "CPU s / episode outside the policy | policy s / episode (CPU) | job on the CPU, h |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        m = r["measured"]
        lines.append(
            f"| {r['method']} | {int(m['jobs'])} | {m['samples_per_s']:.0f} | "
            f"{1e3 * r['cpu_tflops']:.1f} | {m['cycles']:.1f} | {m['outside_policy_s']:.1f} | "
            f"{m['policy_s']:.1f} | {m['job_wall_h']:.2f} |"
        )
    for rate in est["tflops"]:
        total = sum(r["per_rate"][str(rate)]["all_jobs_gpu_h"] for r in rows)
        n = sum(r["paper_trainings"] for r in rows)
        lines += [
            "",
            f"### At an assumed {rate:g} TFLOP/s sustained per GPU",
            "",
            "| method | trainings | training, GPU h / job | evaluation policy, GPU h / job | "
            "evaluation simulator + renderer, CPU core-h / job | one job, h | all its jobs, GPU h |",
            "|---|---|---|---|---|---|---|",
        ]
        for r in rows:
            e = r["per_rate"][str(rate)]
            lines.append(
                f"| {r['method']} | {r['paper_trainings']} | {_h(e['train_gpu_h'])} | "
                f"{_h(e['eval_gpu_h'])} | {_h(e['eval_cpu_core_h'])} | {_h(e['job_h'])} | "
                f"{_h(e['all_jobs_gpu_h'])} |"
            )
        lines += [
            "",
            f"{n} trainings, {_h(total)} GPU-hours held in all: on 8 GPUs about "
            f"{math.ceil(total / 8)} h of wall time, on 32 about {math.ceil(total / 32)} h "
            "(jobs of unequal length leave GPUs idle at the end).",
        ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> None:
    ap = command_parser(__doc__)
    ap.add_argument("record", type=Path, help="the CPU campaign's record (analysis/results/NAME)")
    ap.add_argument("--sweep", default="heatmap", help="the paper-sized sweep (sweeps/NAME.yaml)")
    ap.add_argument("--tflops", type=float, nargs="+", default=list(TFLOPS))
    ap.add_argument("--out", type=Path, help="keep the estimate as OUT/estimate.json")
    ap.add_argument("--page", type=Path, help="write the estimate's page (markdown)")
    args = ap.parse_args(argv)
    with bad_input_exits():
        if not (SWEEPS / f"{args.sweep}.yaml").is_file():
            raise UserError(f"no sweeps/{args.sweep}.yaml: --sweep names a sweep file's stem")
        est = estimate(args.record, args.sweep, tuple(args.tflops))
    text = markdown(est)
    if args.out:
        from mtpi.core.provenance import code_version

        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "estimate.json").write_text(
            json.dumps({**est, "code": code_version()}, indent=2)
        )
    if args.page:
        from mtpi.analysis.report import write_generated

        write_generated(args.page, "mtpi.bench.cluster", argv, text)
    print(text)


if __name__ == "__main__":
    main()
