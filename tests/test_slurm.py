"""Sweeps through a real Slurm: a one-node cluster on this machine (``tests/slurm/cluster.py``),
the tiny sweep of ``test_sweeps`` submitted by Hydra's submitit launcher (``hydra/launcher=
slurm``, as docs/sweeps.md says), its records the same as the same sweep run locally; a job
cancelled with ``scancel`` while it trains and finished by the same command again; a job that
fails showing its status and its Slurm log in the report; a wrong partition a one-line error.

Run by ``bash .ci/run`` as its own step (``pytest -m slurm``, ~3 min); skipped, with the reason,
where the daemons cannot run (not root, packages missing)."""

from __future__ import annotations

import json
import re
import signal
import subprocess
import time
from pathlib import Path

import pytest

from mtpi.analysis.report import write_report
from mtpi.analysis.sweep import load_sweep
from tests.factories import GRID, env, sweep_command
from tests.slurm.cluster import PARTITION, install, one_node_cluster, unavailable

pytestmark = pytest.mark.slurm

# the launcher's fields a user sets (conf/hydra/launcher/slurm.yaml), sized for this node
LAUNCHER = [
    "hydra/launcher=slurm",
    f"hydra.launcher.partition={PARTITION}",
    "hydra.launcher.gpus_per_node=0",
    "hydra.launcher.cpus_per_task=1",
    "hydra.launcher.mem_gb=2",
    "hydra.launcher.timeout_min=20",
]
JOBS = ["experiment=quickstart", "data.robot_demos=1", "data.human_demos=0,2"]
TIMING = ("wall_s", "core_s", "time_s", "timing_ms_per_cycle", "timing_ms_per_step", "seconds",
          "samples_per_s", "data_fraction")  # fmt: skip


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    install()
    reason = unavailable()
    if reason:
        pytest.skip(reason)
    with one_node_cluster(tmp_path_factory.mktemp("slurm")) as slurm_env:
        yield {**env(), **slurm_env}


def tiny(sweep_dir: Path, *extra: str, jobs=JOBS, cache: Path | None = None) -> list[str]:
    return [c for c in sweep_command(sweep_dir, *extra, cache=cache) if c not in GRID] + list(jobs)


def run(cmd: list[str], environ: dict, cwd: Path) -> subprocess.CompletedProcess:
    cwd.mkdir(parents=True, exist_ok=True)
    return subprocess.run(cmd, cwd=cwd, env=environ, capture_output=True, text=True, timeout=600)


def comparable(record, path=""):
    """A record without its timings, machine paths and provenance of where it ran."""
    # collect: the second sweep finds the stores the first collected (one cache for both)
    skip = (*TIMING, "checkpoint", "code", "scheduler", "out", "path", "wandb_id", "collect")
    if isinstance(record, dict):
        return {k: comparable(v, f"{path}.{k}") for k, v in record.items() if k not in skip}
    if isinstance(record, list):
        return [comparable(v, path) for v in record]
    if isinstance(record, float):
        return round(record, 5)
    return record


def records(sweep_dir: Path) -> dict:
    """Each job's results.json and eval/results.json, by job folder name."""
    out = {}
    for res in sorted(sweep_dir.glob("*/results.json")):
        ev = res.parent / "eval" / "results.json"
        job = re.sub(r"_[0-9a-f]{8}$", "", res.parent.name)  # the launcher's overrides' hash
        out[job] = {
            "run": comparable(json.loads(res.read_text())),
            "eval": comparable(json.loads(ev.read_text())) if ev.exists() else None,
        }
    return out


def test_a_sweep_through_slurm_gives_the_local_sweeps_records(cluster, tmp_path):
    cache = tmp_path / "cache"  # one set of stores for both
    local = tmp_path / "local" / "heatmap_mini"
    assert run(tiny(local, cache=cache), env(), local.parent).returncode == 0
    slurm = tmp_path / "slurm" / "heatmap_mini"
    proc = run(tiny(slurm, *LAUNCHER, cache=cache), cluster, slurm.parent)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert list((slurm / ".submitit").rglob("*_log.out")), "no Slurm job log"
    here, there = records(local), records(slurm)
    assert sorted(here) == sorted(there) and len(here) == 2
    for job in here:
        assert there[job] == here[job], job
    ran = json.loads(next(slurm.glob("*/results.json")).read_text())["scheduler"]
    assert ran["slurm_job_id"] and Path(ran["log"]).exists()


def test_a_cancelled_job_resumes_and_a_failed_one_shows_its_log(cluster, tmp_path):
    sweep_dir = tmp_path / "cancel" / "heatmap_mini"
    # one job trains long enough to be cancelled; robot demos 5 > the store's 2: it fails
    cmd = tiny(
        sweep_dir, *LAUNCHER, "trainer.steps=150",
        jobs=["experiment=quickstart", "data.robot_demos=1,5", "data.human_demos=0"],
    )  # fmt: skip
    sweep_dir.parent.mkdir(parents=True)
    first = subprocess.Popen(
        cmd, cwd=sweep_dir.parent, env=cluster, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        text=True,
    )  # fmt: skip
    try:
        cancel_while_training(first, sweep_dir, cluster)
    finally:
        if first.poll() is None:
            first.kill()
    again = run(cmd, cluster, sweep_dir.parent)  # the same command: the rest is finished
    df = load_sweep(sweep_dir).set_index("data.robot_demos")
    assert df.loc[1, "status"] == "ok" and df.loc[5, "status"] == "failed", again.stderr[-2000:]
    trained = json.loads(next(sweep_dir.glob("*robot_demos=1,*/train/results.json")).read_text())
    assert trained["resumed_from_step"] and trained["steps"] == 150  # continued, not restarted
    summary = (write_report(sweep_dir) / "summary.md").read_text()
    failed = [line for line in summary.splitlines() if "robot_demos=5" in line and "failed" in line]
    assert failed and "its log:" in failed[0] and "_log.out" in failed[0]


def cancel_while_training(first: subprocess.Popen, sweep_dir: Path, cluster: dict) -> None:
    """``scancel`` the sweep's running job once it has a checkpoint; stop the launcher."""
    training = sweep_dir / "data.human_demos=0,data.robot_demos=1,experiment=quickstart,seed=0"
    deadline = time.time() + 300
    while time.time() < deadline:
        state = training.parent.glob(f"{training.name}*/train/checkpoints/last.safetensors")
        if any(state):
            break
        time.sleep(0.5)
    else:
        pytest.fail("the job wrote no checkpoint in 5 minutes")
    jobs = subprocess.run(["squeue", "-h", "-o", "%i %T"], env=cluster, capture_output=True,
                          text=True).stdout.split("\n")  # fmt: skip
    running = [line.split()[0] for line in jobs if line.endswith("RUNNING")]
    assert running, jobs
    subprocess.run(["scancel", *running], env=cluster, check=True)
    # without accounting (sacct) submitit cannot tell a cancelled job from a lost one and waits:
    # the user stops the launcher once squeue shows nothing left (docs/sweeps.md)
    while subprocess.run(["squeue", "-h"], env=cluster, capture_output=True, text=True).stdout:
        time.sleep(0.5)
    first.send_signal(signal.SIGINT)
    first.wait(timeout=60)
    assert first.returncode != 0


def test_a_wrong_partition_is_a_one_line_error(cluster, tmp_path):
    sweep_dir = tmp_path / "bad" / "heatmap_mini"
    bad = [a if "partition" not in a else "hydra.launcher.partition=gpu_typo" for a in LAUNCHER]
    proc = run(tiny(sweep_dir, *bad), cluster, sweep_dir.parent)
    assert proc.returncode == 2 and not list(sweep_dir.glob(".submitit/*"))  # nothing submitted
    assert proc.stderr.strip().splitlines() == [
        "error: hydra.launcher.partition=gpu_typo: this cluster has no such partition; it has"
        f" {PARTITION} (sinfo)"
    ]
