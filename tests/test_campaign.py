"""A campaign's bookkeeping: the pinned commit, the frozen worktree, archiving each finished job
as it changes, and restoring the record's finished jobs into a new worktree."""

import json
import subprocess
from pathlib import Path

import pytest

from mtpi.analysis.campaign import (
    archive_changed,
    commit_record,
    frozen_worktree,
    isa_environment,
    pinned_commit,
    restore_finished,
)
from mtpi.core.errors import UserError
from mtpi.core.records import finished, write_record


def git(root: Path, *args: str) -> str:
    return subprocess.run(
        ["git", "-C", str(root), "-c", "user.name=t", "-c", "user.email=t@t", *args],
        capture_output=True, text=True, check=True,
    ).stdout.strip()  # fmt: skip


@pytest.fixture
def repo(tmp_path):
    root = tmp_path / "repo"
    (root / "sweeps").mkdir(parents=True)
    (root / "sweeps" / "grid.yaml").write_text("# a sweep\n")
    git(root, "init", "-q")
    git(root, "add", ".")
    git(root, "commit", "-qm", "sweep")
    return root


RUN = {"metrics": {}, "train": {}, "wall_s": {}}  # a finished run record's other fields


def make_job(sweep: Path, name: str, status: str, successes=(1, 0)) -> Path:
    job = sweep / name
    (job / ".hydra").mkdir(parents=True)
    for f in ("overrides.yaml", "hydra.yaml", "config.yaml"):
        (job / ".hydra" / f).write_text(f"# {f}\n")
    (job / "train" / "checkpoints").mkdir(parents=True)
    (job / "train" / "checkpoints" / "last.safetensors").write_bytes(b"weights")
    if status == "ok":
        eps = [{"success": bool(s)} for s in successes]
        ev = {"status": "ok", "metrics": {"episodes": eps}, "policy": "p", "trained": {}}
        write_record(job / "eval", "eval", ev)
    record = {"status": status, "eval_results": "eval/results.json", **RUN}
    write_record(job, "run", record if status == "ok" else {"status": status, "error": "E"})
    return job


def test_the_first_launch_pins_a_clean_head_and_later_ones_read_it(repo, tmp_path):
    head = git(repo, "rev-parse", "HEAD")
    record = repo / "analysis" / "results" / "grid"
    assert pinned_commit(repo, record) == head
    (repo / "sweeps" / "grid.yaml").write_text("# changed\n")
    with pytest.raises(UserError, match="uncommitted changes"):
        pinned_commit(repo, record)
    record.mkdir(parents=True)
    (record / "campaign.json").write_text(json.dumps({"commit": "abc", "launches": []}))
    assert pinned_commit(repo, record) == "abc"  # the record's, whatever the checkout is


def test_the_worktree_is_the_pinned_commit_and_refuses_changes(repo, tmp_path):
    head = git(repo, "rev-parse", "HEAD")
    tree = frozen_worktree(repo, head, tmp_path / "campaigns" / "grid")
    assert (tree / "sweeps" / "grid.yaml").read_text() == "# a sweep\n"
    assert frozen_worktree(repo, head, tree) == tree  # a relaunch finds it
    (tree / "sweeps" / "grid.yaml").write_text("# edited in the worktree\n")
    with pytest.raises(UserError, match="has changes"):
        frozen_worktree(repo, head, tree)


def test_finished_jobs_are_archived_once_without_checkpoints_then_restored(tmp_path):
    sweep, record = tmp_path / "multirun" / "grid", tmp_path / "record" / "grid"
    ok = make_job(sweep, "seed=0", "ok")
    make_job(sweep, "seed=1", "failed")
    running = sweep / "seed=2"
    (running / ".hydra").mkdir(parents=True)
    (running / ".hydra" / "overrides.yaml").write_text("[]\n")  # started, no results.json yet
    archived = archive_changed(sweep, record)
    assert sorted(p.name for p in archived) == ["seed=0", "seed=1"]  # a failure is a record too
    assert (record / "seed=0" / "eval" / "results.json").exists()
    assert not list(record.rglob("*.safetensors"))
    assert archive_changed(sweep, record) == []  # nothing changed since
    write_record(ok, "run", {"status": "ok", "eval_results": "eval/results.json", **RUN, "n": 2})
    assert [p.name for p in archive_changed(sweep, record)] == ["seed=0"]
    # a new machine: an empty worktree gets the record's ok jobs, not its failed one
    fresh = tmp_path / "new" / "grid"
    assert restore_finished(record, fresh) == 1
    assert finished(fresh / "seed=0") and not (fresh / "seed=1").exists()
    assert restore_finished(record, fresh) == 0


def test_commit_record_commits_the_record_alone(repo):
    record = repo / "analysis" / "results" / "grid"
    make_job(record, "seed=0", "ok")
    (repo / "sweeps" / "grid.yaml").write_text("# work in progress, not the record's\n")
    commit_record(repo, record, [record / "seed=0"], "grid")
    assert git(repo, "log", "-1", "--format=%B").startswith("grid: 1 job(s) archived")
    assert "seed=0: ok, 1/2" in git(repo, "log", "-1", "--format=%B")
    assert git(repo, "status", "--porcelain") == "M sweeps/grid.yaml"


def test_the_avx2_pins_hold_torch_and_numpy_to_avx2_on_any_chip():
    """A process started with the campaign's pins dispatches no AVX-512 code in torch's ATen
    or numpy's loops, on an AVX-512 chip as on an AVX2 one (where numpy has nothing to pin)."""
    import os
    import sys

    probe = (
        "import torch, numpy.core._multiarray_umath as m;"
        "print(torch.backends.cpu.get_cpu_capability(),"
        " any(m.__cpu_features__[t] for t in m.__cpu_dispatch__ if t.startswith('AVX512')))"
    )
    env = {**os.environ, **isa_environment("avx2")}
    out = subprocess.run(
        [sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True
    )
    assert out.stdout.split() == ["AVX2", "False"]
