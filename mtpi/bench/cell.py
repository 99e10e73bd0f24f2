"""Benchmark: one heatmap cell (train + closed-loop evaluation), timed by stage, optionally
side by side with another revision of the code in the same command.

    python -m mtpi.bench.cell [--robot 10] [--human 50] [--experiment quickstart]
                              [--seeds 0,1] [--jobs 2] [--against REV] [--tiny] [OVERRIDES ...]

The cell is ``python -m mtpi.run experiment=E task=serve data.robot_demos=R
data.human_demos=H`` as ``sweeps/heatmap*.yaml`` runs it. Its stores are collected first, once,
and not timed; then each revision trains and evaluates the cell in a process of its own, ``cwd``
its own checkout (``--against REV``: a git worktree of REV, so ``python -m`` imports that code),
one after the other on the same stores. Printed per revision: training wall and samples/s,
evaluation wall and control steps/s, ms per plan cycle (render / policy / geometry) and per
control step (sim), core-seconds (user + system CPU time of the process and its workers), the
success rate; then the ratios. ``--seeds``: one cell per training seed (``seed=S``); ``--jobs N``:
each revision's cells N at a time, each with its share of the cores (``MTPI_CORES``, as
``hydra/launcher=joblib`` gives a sweep's jobs); the record gives core-seconds per cell and
cells per hour.
``--tiny``: a few seconds of everything (the CI smoke test).
``--same``: with ``--against``, also check that the two revisions behave the same (a refactor's
proof): every logged training metric, the retargeter's and the probes' figures and every
closed-loop episode (its outcome, length and, with ``evaluate.trace=true`` added, each plan's
targets) must be equal, timings aside; prints the first differences and exits 1 if any.
Nothing else should run meanwhile: on 2 cores a second process makes every figure meaningless.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from mtpi.core import paths
from mtpi.core.commands import command_parser
from mtpi.core.errors import exit_with_error
from mtpi.core.overrides import split_override
from mtpi.core.parallel import CORES_ENV, available_cores, core_seconds
from mtpi.core.records import read_record
from mtpi.training.loggers import CLOCK_METRICS

CONF = str(paths.CONF)
GIT = ["git", "-C", str(paths.REPO)]  # this repository's git (worktrees of --against)
TINY = [  # seconds, not minutes: the pipeline end to end on 32 px, 2 steps, one short episode
    "trainer.steps=2",
    "trainer.warmup_steps=1",
    "trainer.val_every=0",
    "data.val_demos=0",
    "data.image_size=32",
    "data.val_samples=8",
    "retarget.epochs=2",
    "collect.robot.record.camera.width=32",
    "collect.robot.record.camera.height=32",
    "evaluate.workers=1",  # and one test scene (--episodes)
    "evaluate.max_steps=32",
    "collect.robot.workers=1",
]


def cell_overrides(args) -> list[str]:
    """The overrides of the cell (what ``mtpi.run`` gets, but for the output folder)."""
    val = 0 if args.tiny else 2  # data.val_demos of the presets
    return [
        f"experiment={args.experiment}",
        f"task={args.task}",
        f"data.robot_demos={args.robot}",
        f"data.human_demos={args.human}",
        f"collect.robot.num_episodes={args.robot + val}",
        f"collect.human.num_episodes={max(args.human + val, 1)}",
        f"evaluate.num_episodes={args.episodes}",
        "progress=false",
        *(TINY if args.tiny else []),
        *args.overrides,
    ]


def collect_stores(overrides: list[str]) -> tuple[list[str], int]:
    """Fill the cell's stores (this checkout's collection; untimed); returns the overrides that
    point every revision at them, and the cell's batch size."""
    from hydra import compose, initialize_config_dir

    from mtpi.config import register, typed
    from mtpi.experiment import collect_missing

    register()
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        cfg = typed(compose("run", overrides=[*overrides, "out=unused"]))
    collect_missing(cfg)
    paths = [  # absolute: the other revision runs in its own folder
        f"data.{emb}_path={Path(getattr(cfg.data, f'{emb}_path')).resolve()}"
        for emb in ("robot", "human")
        if getattr(cfg.data, f"{emb}_path") is not None
    ]
    return paths, cfg.trainer.batch_size


def start_cell(checkout: Path, overrides: list[str], out: Path, cores: int | None = None):
    """``python -m mtpi.run`` in ``checkout`` (``cores``: its share, else every core), started."""
    cmd = [sys.executable, "-m", "mtpi.run", *overrides, f"out={out}", f"hydra.run.dir={out}"]
    env = {**os.environ, "PYTHONPATH": ""}  # the checkout's own mtpi, not an installed one
    if cores is not None:
        env.update({CORES_ENV: str(cores), "OMP_NUM_THREADS": str(cores)})
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "cell.log", "w") as log:  # a file: side-by-side cells cannot fill a pipe
        return subprocess.Popen(cmd, cwd=checkout, env=env, stdout=log, stderr=subprocess.STDOUT)


def run_cells(
    checkout: Path, cells: list[tuple[list[str], Path]], batch: int, jobs: int
) -> tuple[list[dict], float]:
    """The cells (overrides, output folder) in ``checkout``, ``jobs`` at a time with a share of
    the cores each; their figures and the wall time of them all."""
    cores = max(1, available_cores() // jobs) if jobs > 1 else None
    rows, t0 = [], time.perf_counter()
    for i in range(0, len(cells), jobs):
        group = cells[i : i + jobs]
        c0, s0 = core_seconds(own=False), time.perf_counter()
        procs = [start_cell(checkout, o, out, cores) for o, out in group]
        for proc in procs:
            proc.wait()
        wall, cpu = time.perf_counter() - s0, core_seconds(own=False) - c0
        for proc, (_, out) in zip(procs, group, strict=True):
            if proc.returncode != 0:
                tail = "\n".join((out / "cell.log").read_text().strip().splitlines()[-5:])
                raise SystemExit(f"error: the cell failed in {checkout}:\n{tail}")
        for _, out in group:  # side by side: each cell's own core-s from its record
            row = cell_figures(checkout, out, batch, wall)
            row["core_s"] = cpu if len(group) == 1 else sum(row["stage_core_s"].values())
            rows.append(row)
    return rows, time.perf_counter() - t0


def cell_figures(checkout: Path, out: Path, batch: int, wall: float) -> dict:
    """One finished cell's figures (run in ``checkout``, written to ``out``), from its results."""
    result = read_record(out / "results.json")
    if result.get("status") == "skipped":  # e.g. DP with human demos: nothing was trained
        exit_with_error(f"the cell was skipped: {result.get('reason')}; change its overrides")
    evaluation = read_record(out / result["eval_results"])
    em, steps = evaluation["metrics"], result["train"]["steps"]
    eval_steps = sum(e["length_steps"] for e in em["episodes"])
    return {
        "code": result["train"].get("code") or {"path": str(checkout)},
        "train_s": result["wall_s"]["train"],
        "samples_per_s": steps * batch / result["wall_s"]["train"],
        "torch_threads": result["train"].get("torch_threads"),
        "eval_s": result["wall_s"]["eval"],
        "eval_steps_per_s": eval_steps / result["wall_s"]["eval"],
        "ms_per_cycle": em["timing_ms_per_cycle"],
        "ms_per_step": em.get("timing_ms_per_step", {}),
        "stage_core_s": result.get("core_s", {}),  # train / eval (revisions that record it)
        "wall_s": wall,
        "success": em["success_rate"],
        "episodes": em["num_episodes"],
    }


TIMING = {*CLOCK_METRICS, "seconds", "wall_s"}
TRAIN_FIGURES = ("steps", "retargeter", "domain_probe_init", "keypoint_probe", "metrics")


def behaviour(out: Path) -> dict:
    """What a cell did, timings aside: the training log (step by step), the training record's
    figures and the evaluation's episodes (``out``: a finished cell's folder)."""

    def untimed(x):
        if isinstance(x, dict):
            return {k: untimed(v) for k, v in x.items() if k not in TIMING}
        return [untimed(v) for v in x] if isinstance(x, list) else x

    result = read_record(out / "results.json")
    train = read_record(out / "train" / "results.json")
    log = [json.loads(line) for line in (out / "train" / "metrics.jsonl").read_text().splitlines()]
    episodes = read_record(out / result["eval_results"])["metrics"]["episodes"]
    return untimed(
        {
            "train_log": log,
            "train": {k: train.get(k) for k in TRAIN_FIGURES},
            "episodes": episodes,
        }
    )


def differences(a, b, where: str = "") -> list[str]:
    """Where two behaviours (``behaviour``) differ: ``path: a != b``, the first few."""
    if isinstance(a, dict) and isinstance(b, dict):
        found = []
        for k in sorted(set(a) | set(b), key=str):
            if k not in a or k not in b:
                found.append(f"{where}/{k}: only in {'the first' if k in a else 'the second'}")
            else:
                found += differences(a[k], b[k], f"{where}/{k}")
        return found
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{where}: {len(a)} items != {len(b)}"]
        return [
            d
            for i, (x, y) in enumerate(zip(a, b, strict=True))
            for d in differences(x, y, f"{where}[{i}]")
        ]
    return [] if a == b else [f"{where}: {a!r} != {b!r}"]


def worktree(rev: str, root: Path) -> Path:
    """A checkout of ``rev`` (a commit, branch or tag of this repository) under ``root``."""
    path = root / "against"
    proc = subprocess.run(
        [*GIT, "worktree", "add", "--detach", str(path), rev], capture_output=True, text=True
    )
    if proc.returncode != 0:
        exit_with_error(f"cannot check out {rev!r}: {proc.stderr.strip().splitlines()[-1]}")
    return path


def _cpu_model() -> str | None:
    try:
        lines = Path("/proc/cpuinfo").read_text().splitlines()
    except OSError:
        return None
    return next((ln.split(":", 1)[1].strip() for ln in lines if ln.startswith("model name")), None)


def machine() -> dict:
    """Where the figures were taken: they hold for one machine only."""
    import platform

    import torch

    from mtpi.core.parallel import available_cores

    return {
        "cores": available_cores(),
        "processor": _cpu_model() or platform.machine(),
        "cpu_capability": torch.backends.cpu.get_cpu_capability(),
        "torch": torch.__version__,
        "gpu": torch.cuda.get_device_name(0) if torch.cuda.is_available() else None,
    }


def format_row(name: str, r: dict) -> str:
    cyc, step = r["ms_per_cycle"], r["ms_per_step"]
    per = {k: v for k, v in r["stage_core_s"].items() if k != "collect"}
    stages = f" ({', '.join(f'{k} {v:.0f}' for k, v in per.items())})" if per else ""
    return (
        f"{name}: train {r['train_s']:.1f} s ({r['samples_per_s']:.0f} samples/s) | eval {r['eval_s']:.1f} s "
        f"({r['eval_steps_per_s']:.0f} steps/s; per cycle render {cyc['render']:.1f} ms, policy "
        f"{cyc['policy']:.1f} ms, geometry {cyc['geometry']:.2f} ms; per step sim "
        f"{step.get('sim', float('nan')):.2f} ms) | {r['core_s']:.0f} core-s{stages}, "
        f"{r['wall_s']:.0f} s wall | success {r['success']:.0%} of {r['episodes']}"
    )


def format_summary(s: dict) -> str:
    return (
        f"{s['core_s_per_cell']:.0f} core-s per cell, {s['cells_per_hour']:.2f} cells per hour "
        f"({s['jobs']} at a time), mean success {s['success']:.0%}"
    )


def main(argv: list[str] | None = None) -> None:
    ap = command_parser(__doc__)
    ap.add_argument("--task", default="serve")
    ap.add_argument("--experiment", default="quickstart", help="quickstart | quickstart_dp | ...")
    ap.add_argument("--robot", type=int, default=10, help="robot demos (data.robot_demos)")
    ap.add_argument("--human", type=int, default=50, help="human demos (0 for DP / ACT)")
    ap.add_argument("--episodes", type=int, help="test scenes (default 50, --tiny 1)")
    ap.add_argument("--seeds", default="0", help="training seeds, a cell each: 0,1")
    ap.add_argument("--jobs", type=int, default=1, help="cells run at once (a share of cores each)")
    ap.add_argument("--against", metavar="REV", help="also run the cells with this git revision")
    ap.add_argument("--tiny", action="store_true", help="seconds of everything (a smoke test)")
    ap.add_argument(
        "--same", action="store_true", help="with --against: fail unless both behave the same"
    )
    ap.add_argument("--out", help="where the runs go (default: a temporary folder)")
    ap.add_argument("overrides", nargs="*", help="more Hydra overrides of the cell")
    args = ap.parse_args(argv)
    if args.same and not args.against:
        ap.error("--same compares two revisions: give --against REV")
    if args.episodes is None:
        args.episodes = 1 if args.tiny else 50
    root = Path(args.out or tempfile.mkdtemp(prefix="mtpi_bench_cell_"))
    overrides = cell_overrides(args)
    stores, batch = collect_stores(overrides)
    named = {split_override(s)[0] for s in stores}  # a given store path, now absolute
    overrides = [o for o in overrides if split_override(o)[0] not in named] + stores
    print(f"bench.cell: {' '.join(overrides)}")
    runs = {"this checkout": paths.REPO}
    if args.against:
        runs[args.against] = worktree(args.against, root)
    seeds = [int(x) for x in args.seeds.split(",")]
    rows, summary = {}, {}
    try:
        for i, (name, checkout) in enumerate(runs.items()):
            cells = [([*overrides, f"seed={s}"], root / f"run{i}_seed{s}") for s in seeds]
            got, wall = run_cells(checkout, cells, batch, args.jobs)
            for s, row in zip(seeds, got, strict=True):
                rows[f"{name} seed {s}"] = row
                print(format_row(f"{name} seed {s}", row), flush=True)
            summary[name] = {
                "jobs": args.jobs,
                "core_s_per_cell": sum(r["core_s"] for r in got) / len(got),
                "cells_per_hour": 3600 * len(got) / wall,
                "success": sum(r["success"] for r in got) / len(got),
                "code": got[0]["code"],
            }
            print(f"  {name}: {format_summary(summary[name])}; code {got[0]['code']}")
    finally:
        if args.against:
            subprocess.run(
                [*GIT, "worktree", "remove", "--force", str(runs[args.against])],
                capture_output=True,
            )
    if args.against:
        new, ref = summary["this checkout"], summary[args.against]
        print(
            f"this checkout / {args.against}: core-s per cell "
            f"{new['core_s_per_cell'] / ref['core_s_per_cell']:.2f}, cells per hour "
            f"{new['cells_per_hour'] / ref['cells_per_hour']:.2f}, mean success "
            f"{new['success']:.0%} vs {ref['success']:.0%} over {len(seeds)} seed(s)"
        )
    record = {"command": ["python", "-m", "mtpi.bench.cell", *(argv or sys.argv[1:])]}
    record.update(machine=machine(), cell=overrides, seeds=seeds, rows=rows, summary=summary)
    if args.same:
        record["differences"] = {
            s: differences(behaviour(root / f"run0_seed{s}"), behaviour(root / f"run1_seed{s}"))
            for s in seeds
        }
    (root / "bench_cell.json").write_text(json.dumps(record, indent=2))
    print(f"figures: {root / 'bench_cell.json'}")
    if args.same:
        for s, found in record["differences"].items():
            verdict = "behave the same" if not found else f"differ in {len(found)} place(s):"
            print(f"seed {s}: this checkout and {args.against} {verdict}")
            for line in found[:10]:
                print(f"  {line}")
        if any(record["differences"].values()):
            sys.exit(1)


if __name__ == "__main__":
    main()
