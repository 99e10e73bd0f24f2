"""Which mtpi code produced a result: the checkout the *imported* package lives in, its commit,
and whether its files differ from that commit. Written into every ``results.json``, so two runs
that disagree can be told apart by their code (``python -m`` imports the package under the
working directory before ``PYTHONPATH``: a run can use another checkout than the one meant)."""

from __future__ import annotations

import functools
import subprocess
from pathlib import Path

import mtpi


def _git(root: Path, *args: str) -> str | None:
    try:
        done = subprocess.run(
            ["git", "-C", str(root), *args], capture_output=True, text=True, timeout=10
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    return done.stdout.strip() if done.returncode == 0 else None


@functools.cache
def code_version() -> dict:
    """``{"path": the imported mtpi package's folder, "commit": its checkout's HEAD (None outside
    a git checkout), "dirty": whether mtpi/ has uncommitted changes (None without a commit)}``,
    read once per process: every entry point calls it when its job starts (``mtpi.cli``), so a
    record names the code its modules were imported from, not a HEAD that moved during the job."""
    package = Path(mtpi.__file__).resolve().parent
    commit = _git(package, "rev-parse", "HEAD")
    status = _git(package, "status", "--porcelain", "--", ".") if commit else None
    return {
        "path": str(package),
        "commit": commit,
        "dirty": None if status is None else bool(status),
    }


# the packages whose versions decide a result: the networks' kernels, the arrays, the simulator
# and its scenes, the schedulers
RESULT_PACKAGES = ("torch", "numpy", "mujoco", "robosuite", "diffusers", "scipy")


@functools.cache
def package_versions() -> dict:
    """``{package: installed version (None if absent)}`` of ``RESULT_PACKAGES`` and Python,
    read from the installed metadata (nothing is imported)."""
    import platform
    from importlib.metadata import PackageNotFoundError, version

    def installed(name: str) -> str | None:
        try:
            return version(name)
        except PackageNotFoundError:
            return None

    return {"python": platform.python_version(), **{n: installed(n) for n in RESULT_PACKAGES}}


@functools.cache
def cpu_info() -> dict:
    """``{"model": the CPU's model name, "avx512": whether it has AVX-512}`` (Linux; None where
    /proc/cpuinfo is absent): the machine class a record ran on. torch's own kernel choice
    (``cpu_capability``) can be pinned lower (``ATEN_CPU_CAPABILITY=avx2``); this is the chip."""
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return {"model": None, "avx512": None}
    fields = dict(
        line.split(":", 1) for line in text.splitlines()[:40] if ":" in line
    )  # the first processor's block
    fields = {k.strip(): v.strip() for k, v in fields.items()}
    return {
        "model": fields.get("model name"),
        "avx512": "avx512f" in fields.get("flags", "").split(),
    }


def chip_class(cpu: dict | None) -> str | None:
    """``AMD EPYC (AVX-512)`` / ``AMD EPYC (no AVX-512)``: a record's ``cpu_info`` as one
    label; None where it was not recorded."""
    if not cpu or not cpu.get("model"):
        return None
    flag = {True: " (AVX-512)", False: " (no AVX-512)"}.get(cpu.get("avx512"), "")
    return cpu["model"] + flag


def scheduler() -> dict | None:
    """Where a cluster ran this job: ``{"slurm_job_id", "log"}`` (``log``: submitit's stdout file
    of the job, where its traceback lands) inside a Slurm job, else None."""
    import os

    job = os.environ.get("SLURM_JOB_ID")
    if not job:
        return None
    try:
        import submitit

        log = str(submitit.JobEnvironment().paths.stdout)
    except Exception:  # a Slurm job not started by submitit (srun / sbatch by hand)
        log = None
    array = os.environ.get("SLURM_ARRAY_JOB_ID")
    task = os.environ.get("SLURM_ARRAY_TASK_ID")
    return {"slurm_job_id": f"{array}_{task}" if array and task else job, "log": log}
