"""A one-node Slurm cluster on this machine, for tests: munged, slurmctld and slurmd started
without systemd from a folder of their own, stopped by their process ids.

    with one_node_cluster(tmp_path) as env:     # env: os.environ with SLURM_CONF
        subprocess.run(["sinfo"], env=env)

Needs Debian's ``slurmctld slurmd slurm-client munge`` (``install()`` gets them as root) and
root to run the daemons. ``unavailable()`` says in one line why a cluster cannot start here.
"""

from __future__ import annotations

import contextlib
import os
import re
import shutil
import signal
import socket
import subprocess
import time
from pathlib import Path

PACKAGES = ("slurmctld", "slurmd", "slurm-client", "munge")
BINARIES = ("slurmctld", "slurmd", "munged", "sinfo", "sbatch", "scancel", "squeue")
PARTITION = "debug"


def install() -> None:
    """The Debian packages, where missing and root (the daemons' systemd units stay unused)."""
    if all(shutil.which(b) for b in BINARIES) or os.geteuid() != 0 or not shutil.which("apt-get"):
        return
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    subprocess.run(["apt-get", "update", "-qq"], env=env, check=False, capture_output=True)
    subprocess.run(
        ["apt-get", "install", "-y", "-qq", "--no-install-recommends", *PACKAGES],
        env=env, check=False, capture_output=True,
    )  # fmt: skip


def unavailable() -> str | None:
    """Why no cluster can start here (None: it can)."""
    if os.geteuid() != 0:
        return "a one-node Slurm needs root to run slurmd and munged"
    missing = [b for b in BINARIES if not shutil.which(b)]
    if missing:
        return f"missing {' '.join(missing)}: apt-get install {' '.join(PACKAGES)}"
    return None


def node_config() -> str:
    """This host's ``NodeName=... CPUs=... RealMemory=...`` line, as slurmd measures it."""
    out = subprocess.run(["slurmd", "-C"], capture_output=True, text=True, check=True).stdout
    line = out.splitlines()[0]
    cpus = re.search(r"CPUs=(\d+)", line).group(1)
    memory = re.search(r"RealMemory=(\d+)", line).group(1)
    return f"NodeName={socket.gethostname()} CPUs={cpus} RealMemory={memory} State=UNKNOWN"


def write_config(root: Path) -> Path:
    """A minimal slurm.conf for this host under ``root``: one node, one partition."""
    host = socket.gethostname()
    for d in ("state", "spool", "log"):
        (root / d).mkdir(parents=True, exist_ok=True)
    conf = root / "slurm.conf"
    conf.write_text(
        "\n".join(
            [
                "ClusterName=mtpitest",
                f"SlurmctldHost={host}",
                "SlurmUser=root",
                "SlurmdUser=root",
                "AuthType=auth/munge",
                f"AuthInfo=socket={root / 'munge.socket'}",
                f"StateSaveLocation={root / 'state'}",
                f"SlurmdSpoolDir={root / 'spool'}",
                f"SlurmctldPidFile={root / 'slurmctld.pid'}",
                f"SlurmdPidFile={root / 'slurmd.pid'}",
                f"SlurmctldLogFile={root / 'log' / 'slurmctld.log'}",
                f"SlurmdLogFile={root / 'log' / 'slurmd.log'}",
                "SlurmctldPort=16817",
                "SlurmdPort=16818",
                "ProctrackType=proctrack/linuxproc",
                "TaskPlugin=task/none",
                "MpiDefault=none",
                "ReturnToService=2",
                "SchedulerType=sched/backfill",
                "SelectType=select/cons_tres",
                "SelectTypeParameters=CR_Core_Memory",
                "JobAcctGatherType=jobacct_gather/none",
                "AccountingStorageType=accounting_storage/none",
                "KillWait=5",
                node_config(),
                f"PartitionName={PARTITION} Nodes={host} Default=YES MaxTime=INFINITE State=UP",
                "",
            ]
        )
    )
    return conf


def _start(cmd: list[str], pid_file: Path, env: dict) -> int:
    subprocess.run(cmd, env=env, check=True, capture_output=True)
    for _ in range(100):
        if pid_file.exists() and pid_file.read_text().strip():
            return int(pid_file.read_text().strip())
        time.sleep(0.1)
    raise RuntimeError(f"{cmd[0]} wrote no pid file {pid_file}")


def wait_idle(env: dict, timeout_s: float = 60) -> None:
    """Until ``sinfo`` shows the node idle."""
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        out = subprocess.run(
            ["sinfo", "-h", "-o", "%T"], env=env, capture_output=True, text=True
        ).stdout
        if "idle" in out:
            return
        time.sleep(0.5)
    raise RuntimeError(f"the Slurm node is not idle after {timeout_s:.0f} s: sinfo says {out!r}")


@contextlib.contextmanager
def one_node_cluster(root: Path):
    """Start munged, slurmctld and slurmd under ``root``; yields the environment whose
    ``SLURM_CONF`` the clients (sbatch, submitit) use; stops exactly those daemons."""
    root.mkdir(parents=True, exist_ok=True)
    conf = write_config(root)
    env = {**os.environ, "SLURM_CONF": str(conf)}
    key = root / "munge.key"
    key.write_bytes(os.urandom(128))
    key.chmod(0o600)
    pids = []
    try:
        pids.append(
            _start(
                ["munged", "--force", f"--key-file={key}", f"--socket={root / 'munge.socket'}",
                 f"--pid-file={root / 'munged.pid'}", f"--log-file={root / 'log' / 'munged.log'}",
                 f"--seed-file={root / 'munged.seed'}"],
                root / "munged.pid", env,
            )
        )  # fmt: skip
        pids.append(_start(["slurmctld", "-f", str(conf)], root / "slurmctld.pid", env))
        pids.append(_start(["slurmd", "-f", str(conf)], root / "slurmd.pid", env))
        wait_idle(env)
        yield env
    finally:
        for pid in reversed(pids):
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGTERM)
        for pid in pids:
            for _ in range(50):
                try:
                    os.kill(pid, 0)
                except ProcessLookupError:
                    break
                time.sleep(0.1)
