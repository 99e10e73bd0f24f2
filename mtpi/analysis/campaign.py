"""A sweep run as a campaign: from a frozen worktree at one commit, each finished job archived
into the sweep's record and committed as it finishes, the same command again resuming it (also
on a new machine, from the committed record).

    python -m mtpi.analysis.campaign sweeps/heatmap_cpu.yaml [--jobs 2] [--no-commit]
    python -m mtpi.analysis.campaign sweeps/heatmap_cpu.yaml --rerun JOB   # a new chip's check

- The first launch pins the repository's HEAD (which must be clean) in the record's
  ``campaign.json``; every later launch runs that commit, in a worktree of it
  (``--root``/NAME-COMMIT), so every job's code is the same whatever main has become since.
- Jobs run with ``hydra/launcher=joblib hydra.launcher.n_jobs=JOBS`` (a core each on 2 cores)
  and every numeric library pinned to one instruction set (``--isa``, default avx2: torch's
  ATen kernels, MKL's BLAS, oneDNN's convolutions and numpy's SIMD loops, ``ISA_PINS``), so
  chips of different classes compute the same numbers; each launch's chip and pins are logged.
  Measured on an AVX-512 chip against AVX2 records (docs/results/heatmap_cpu_avx512.md,
  heatmap_cpu_rerun.md): ATen's pin alone left training off from the first logged step; with
  MKL's and oneDNN's too, training was identical but 16 of 50 evaluation episodes differed
  (numpy's AVX-512 loops in the closed loop); with numpy's, all 50 were identical.
- A job whose ``results.json`` changed (ok, failed or skipped) is archived
  (``archive.archive_job``) into ``analysis/results/NAME`` and committed there alone.
- A relaunch first copies the record's finished jobs into the worktree's sweep folder, so the
  sweep (``resume=true``) leaves them alone even where the worktree is new.
"""

from __future__ import annotations

import contextlib
import datetime
import json
import logging
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

from mtpi.analysis.archive import RECORD, archive_job
from mtpi.analysis.sweep import job_folders
from mtpi.core import paths
from mtpi.core.commands import bad_input_exits, command_parser
from mtpi.core.errors import UserError
from mtpi.core.provenance import cpu_info
from mtpi.core.records import read_record

STATE = "campaign.json"  # in the record: the pinned commit and each launch
# --isa -> the environment that caps each numeric library at that instruction set; numpy's
# own SIMD dispatch too (its AVX-512 groups: SVML's sin, cos, exp ... differ in the last bit)
NUMPY_AVX512 = "AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL AVX512_SPR"
ISA_PINS = {
    "avx2": {
        "ATEN_CPU_CAPABILITY": "avx2",
        "MKL_ENABLE_INSTRUCTIONS": "AVX2",
        "ONEDNN_MAX_CPU_ISA": "AVX2",
        "NPY_DISABLE_CPU_FEATURES": NUMPY_AVX512,
    },
    "avx512": {
        "ATEN_CPU_CAPABILITY": "avx512",
        "MKL_ENABLE_INSTRUCTIONS": "AVX512",
        "ONEDNN_MAX_CPU_ISA": "AVX512_CORE",
    },
}
POLL_S = 60


def isa_environment(isa: str) -> dict[str, str]:
    """``ISA_PINS[isa]`` for this chip: a chip without AVX-512 has none of numpy's to disable (and
    numpy may refuse the attempt), so numpy's pin is left out there."""
    pins = dict(ISA_PINS[isa])
    if not cpu_info()["avx512"]:
        pins.pop("NPY_DISABLE_CPU_FEATURES", None)
    return pins


def job_environment(tree: Path, isa: str) -> dict[str, str]:
    """The environment every job of the campaign runs in: the worktree's code, pinned kernels."""
    return {**os.environ, **isa_environment(isa), "PYTHONPATH": str(tree)}


def sweep_command(name: str) -> list[str]:
    """``python -m mtpi.run`` of ``sweeps/NAME.yaml`` (run in the worktree)."""
    return [sys.executable, "-m", "mtpi.run", "--config-dir", "sweeps", "--config-name", name]


log = logging.getLogger("mtpi.analysis.campaign")  # not __name__: "__main__" under python -m


def git(repo: Path, *args: str, check: bool = True) -> str:
    done = subprocess.run(["git", "-C", str(repo), *args], capture_output=True, text=True)
    if check and done.returncode != 0:
        raise UserError(f"git {' '.join(args)} in {repo}: {done.stderr.strip()}")
    return done.stdout.strip()


def pinned_commit(repo: Path, record: Path) -> str:
    """The campaign's commit: the one ``campaign.json`` names, else HEAD (clean) at this first
    launch."""
    state = record / STATE
    if state.exists():
        return json.loads(state.read_text())["commit"]
    if git(repo, "status", "--porcelain", "--untracked-files=no"):
        raise UserError(
            f"{repo} has uncommitted changes: a campaign runs one commit; commit them (the sweep"
            " and its protocol first) and launch again"
        )
    return git(repo, "rev-parse", "HEAD")


def frozen_worktree(repo: Path, commit: str, path: Path) -> Path:
    """A detached worktree of ``commit`` at ``path`` (made if missing; never dirty)."""
    if not (path / ".git").exists():
        git(repo, "worktree", "prune")
        path.parent.mkdir(parents=True, exist_ok=True)
        git(repo, "worktree", "add", "--detach", str(path), commit)
    if git(path, "rev-parse", "HEAD") != commit:
        raise UserError(f"the worktree {path} is not at the campaign's commit {commit[:10]}")
    if git(path, "status", "--porcelain", "--untracked-files=no"):
        raise UserError(f"the worktree {path} has changes: remove it and launch again")
    return path


def restore_finished(record: Path, sweep_dir: Path) -> int:
    """Copy the record's ``ok`` jobs into the sweep folder where it lacks them; returns how many."""
    restored = 0
    for job in job_folders(record) if record.exists() else []:
        dst = sweep_dir / job.relative_to(record)
        if (read_record(job / "results.json") or {}).get("status") != "ok":
            continue
        if (read_record(dst / "results.json") or {}).get("status") == "ok":
            continue
        shutil.copytree(job, dst, dirs_exist_ok=True)
        restored += 1
    return restored


def archive_changed(sweep_dir: Path, record: Path) -> list[Path]:
    """Archive each job whose ``results.json`` differs from its archived copy."""
    changed = []
    for job in job_folders(sweep_dir) if sweep_dir.exists() else []:
        src, dst = job / "results.json", record / job.relative_to(sweep_dir) / "results.json"
        if not src.exists() or (dst.exists() and dst.read_bytes() == src.read_bytes()):
            continue
        if (read_record(src) or {}).get("status") not in ("ok", "failed", "skipped"):
            continue
        changed.append(archive_job(job, sweep_dir, record))
    return changed


def job_line(job: Path) -> str:
    """``NAME: ok, 23/50`` for a commit message."""
    res = read_record(job / "results.json") or {}
    status, line = res.get("status"), f"{job.name}: {res.get('status')}"
    ev = read_record(job / "eval" / "results.json") or {}
    if status == "ok" and ev.get("metrics"):
        eps = ev["metrics"]["episodes"]
        line += f", {sum(e['success'] for e in eps)}/{len(eps)}"
    return line


def commit_record(repo: Path, record: Path, jobs: list[Path], name: str) -> None:
    """Commit the record's folder alone (other staged or changed files are left as they are)."""
    rel = str(record.relative_to(repo))
    lines = [job_line(j) for j in jobs]
    message = (
        f"{name}: {len(jobs)} job(s) archived\n\n" + "\n".join(lines)
        if jobs
        else (f"{name}: launched on {cpu_info()['model']}")
    )
    for _ in range(10):  # another git command may hold the index for a moment
        git(repo, "add", "--", rel, check=False)
        done = subprocess.run(
            ["git", "-C", str(repo), "commit", "-q", "-m", message, "--only", "--", rel],
            capture_output=True,
            text=True,
        )
        if done.returncode == 0 or "nothing to commit" in done.stdout + done.stderr:
            return
        time.sleep(3)
    log.warning(f"could not commit {rel}: {done.stderr.strip()}")


def log_launch(record: Path, commit: str, worktree: Path, jobs: int, isa: str) -> None:
    state = record / STATE
    data = json.loads(state.read_text()) if state.exists() else {"commit": commit, "launches": []}
    data["launches"].append(
        {
            "started": datetime.datetime.now().isoformat(timespec="seconds"),
            "cpu": cpu_info(),
            "isa_pins": isa_environment(isa),
            "jobs": jobs,
            "worktree": str(worktree),
        }
    )
    record.mkdir(parents=True, exist_ok=True)
    state.write_text(json.dumps(data, indent=2) + "\n")
    first = data["launches"][0]["cpu"]
    if cpu_info() != first:
        log.warning(
            f"this chip ({cpu_info()}) is not the first launch's ({first}): the jobs of"
            " one comparison run on one machine class; before more jobs count, train one finished"
            " job again here and compare it with the record's: python -m mtpi.analysis.campaign"
            " SWEEP --rerun JOB (docs/sweeps.md, Campaigns)"
        )


def run_campaign(
    sweep_file: Path, jobs: int, root: Path, isa: str, commit_each: bool, extra: list[str]
) -> int:
    repo = paths.REPO
    if not sweep_file.is_file():
        raise UserError(f"no sweep file {sweep_file}: name one in sweeps/ (sweeps/NAME.yaml)")
    name = sweep_file.stem
    record = repo / RECORD / name
    commit = pinned_commit(repo, record)
    tree = frozen_worktree(repo, commit, root / f"{name}-{commit[:10]}")
    if not (tree / "sweeps" / sweep_file.name).is_file():
        raise UserError(f"commit {commit[:10]} has no sweeps/{sweep_file.name}")
    sweep_dir = tree / "multirun" / name
    log.info(f"{name}: commit {commit[:10]}, worktree {tree}")
    log.info(f"restored {restore_finished(record, sweep_dir)} finished jobs from {record}")
    log_launch(record, commit, tree, jobs, isa)
    if commit_each:
        commit_record(repo, record, [], name)
    cmd = sweep_command(name)
    cmd += [f"hydra.launcher.n_jobs={jobs}", "hydra/launcher=joblib"] if jobs > 1 else []
    env = job_environment(tree, isa)
    (tree / "multirun").mkdir(exist_ok=True)
    sweep_log = (tree / "multirun" / f"{name}.log").open("a")
    proc = subprocess.Popen([*cmd, *extra], cwd=tree, env=env, stdout=sweep_log, stderr=sweep_log)
    log.info(f"sweep running (pid {proc.pid}); its log: {sweep_log.name}")
    while True:
        ended = proc.poll() is not None
        changed = archive_changed(sweep_dir, record)
        if changed:
            log.info("\n".join(job_line(j) for j in changed))
            if commit_each:
                commit_record(repo, record, changed, name)
        if ended:
            log.info(f"sweep ended with exit code {proc.returncode}")
            return proc.returncode
        time.sleep(POLL_S)


def rerun_job(sweep_file: Path, job: str, jobs: int, root: Path, isa: str) -> int:
    """Train the record's finished job ``job`` (its folder name) again, here, from the pinned
    worktree with the same pins, into ``multirun/NAME_rerun``; archive it into
    ``analysis/results/NAME_rerun`` and write ``docs/results/NAME_rerun.md`` (``rerun``)."""
    from mtpi.analysis.rerun import write_page

    repo, name = paths.REPO, sweep_file.stem
    record = repo / RECORD / name
    recorded = record / job
    done = read_record(recorded / "results.json") or {}
    if done.get("status") != "ok":
        raise UserError(f"{recorded} is not a finished job of the record: name one of its folders")
    commit = pinned_commit(repo, record)
    tree = frozen_worktree(repo, commit, root / f"{name}-{commit[:10]}")
    sweep_dir = tree / "multirun" / f"{name}_rerun"
    cmd = [*sweep_command(name), "--multirun", "hydra/launcher=joblib"]
    # n_jobs as in the campaign: the same torch threads per job (cores // n_jobs)
    cmd += [f"hydra.launcher.n_jobs={jobs}", f"hydra.sweep.dir={sweep_dir}", *done["overrides"]]
    env = job_environment(tree, isa)
    log.info(f"training {job} again at {commit[:10]} on {cpu_info()} ({isa_environment(isa)})")
    code = subprocess.run(cmd, cwd=tree, env=env).returncode
    again = sweep_dir / job
    if code or (read_record(again / "results.json") or {}).get("status") != "ok":
        log.warning(f"the rerun did not finish (exit code {code}); its folder: {again}")
        return code or 1
    archived = archive_job(again, sweep_dir, repo / RECORD / f"{name}_rerun")
    with contextlib.chdir(repo):  # the page names its records relative to the repository
        page = write_page(
            RECORD / name, RECORD / f"{name}_rerun", Path("docs") / "results" / f"{name}_rerun.md"
        )
    log.info(f"archived {archived}; compared on {page}")
    return 0


def main(argv=None) -> None:
    p = command_parser(__doc__)
    p.add_argument("sweep", type=Path, help="the sweep file (sweeps/NAME.yaml)")
    p.add_argument("--jobs", type=int, default=2, help="jobs side by side (default 2)")
    p.add_argument("--root", type=Path, default=paths.REPO.parent / "campaigns")
    p.add_argument(
        "--isa", default="avx2", choices=sorted(ISA_PINS), help="the kernels' instruction set"
    )
    p.add_argument("--no-commit", action="store_true", help="archive, but do not commit")
    p.add_argument(
        "--rerun",
        metavar="JOB",
        help="train this finished job of the record (its folder name) again here and compare it"
        " with its record (a new machine class's check), instead of running the sweep",
    )
    p.add_argument("overrides", nargs="*", help="more Hydra overrides for the sweep")
    a = p.parse_args(argv)
    with bad_input_exits():
        if a.rerun:
            code = rerun_job(a.sweep, a.rerun, a.jobs, a.root, a.isa)
        else:
            code = run_campaign(a.sweep, a.jobs, a.root, a.isa, not a.no_commit, a.overrides)
    raise SystemExit(code)


if __name__ == "__main__":
    main()
