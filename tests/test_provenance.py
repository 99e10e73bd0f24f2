"""results.json names the code that ran: the imported package's checkout, commit and dirt."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import mtpi
from mtpi.core.provenance import code_version

PACKAGE = Path(mtpi.__file__).resolve().parent
PROBE = (
    "import json; from mtpi.core.provenance import code_version; print(json.dumps(code_version()))"
)


def _git(cwd, *args):
    return subprocess.run(
        ["git", "-c", "user.name=t", "-c", "user.email=t@t", *args],
        cwd=cwd,
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()


def _probe(cwd: Path, script: str = PROBE) -> dict:
    """The JSON that ``script`` (default: code_version()) prints last, run in a fresh interpreter
    started in ``cwd`` (which comes first on sys.path)."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    r = subprocess.run(
        [sys.executable, "-c", script], cwd=cwd, env=env, capture_output=True, text=True
    )
    assert r.returncode == 0, r.stderr[-2000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_package_versions_are_those_the_imported_modules_report():
    """The versions a record names are the ones the running modules report (metadata and
    import agree), for each package that decides a result."""
    import platform

    import mujoco
    import numpy
    import scipy
    import torch

    from mtpi.core.provenance import package_versions

    v = package_versions()
    assert v["python"] == platform.python_version()
    assert v["numpy"] == numpy.__version__ and v["scipy"] == scipy.__version__
    assert v["mujoco"] == mujoco.__version__
    assert v["torch"].split("+")[0] == torch.__version__.split("+")[0]
    assert v["robosuite"] is not None and v["diffusers"] is not None


def test_code_version_is_the_imported_package_and_its_head():
    v = code_version()
    assert v["path"] == str(PACKAGE)
    head = subprocess.run(
        ["git", "-C", PACKAGE, "rev-parse", "HEAD"], capture_output=True, text=True
    )
    assert v["commit"] == (head.stdout.strip() if head.returncode == 0 else None)


def test_a_checkout_under_the_working_directory_is_the_one_named(tmp_path):
    """A copy of mtpi where a run starts shadows the installed one (as `python -m` from another
    checkout does): its results must name the copy, its commit, and edits made after it."""
    shutil.copytree(PACKAGE, tmp_path / "mtpi", ignore=shutil.ignore_patterns("__pycache__"))
    assert _probe(tmp_path) == {
        "path": str((tmp_path / "mtpi").resolve()),
        "commit": None,
        "dirty": None,
    }
    _git(tmp_path, "init", "-q")
    _git(tmp_path, "add", "mtpi")
    _git(tmp_path, "commit", "-q", "-m", "copy")
    head = _git(tmp_path, "rev-parse", "HEAD")
    assert _probe(tmp_path) == {
        "path": str((tmp_path / "mtpi").resolve()),
        "commit": head,
        "dirty": False,
    }
    (tmp_path / "notes.txt").write_text("outside mtpi/: not the code")
    assert _probe(tmp_path)["dirty"] is False
    with open(tmp_path / "mtpi" / "control" / "gripper.py", "a") as f:
        f.write("\n# an edit\n")
    assert _probe(tmp_path) == {
        "path": str((tmp_path / "mtpi").resolve()),
        "commit": head,
        "dirty": True,
    }


JOB_PROBE = """
import json, subprocess, sys
from mtpi.cli import entry_point
from mtpi.core.provenance import code_version

@entry_point("collect")
def main(cfg):
    subprocess.run(["git", "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-q",
                    "--allow-empty", "-m", "a commit made while the job runs"], check=True)
    print(json.dumps(code_version()))

sys.argv = ["probe", "hydra.run.dir=hydra_out", "hydra.output_subdir=null"]
main()
"""


def test_a_job_names_the_commit_it_started_from(tmp_path):
    """A record written at a job's end names the HEAD when the job began: a commit made while a
    sweep job trains (another worktree's merge) did not run in it."""
    shutil.copytree(PACKAGE, tmp_path / "mtpi", ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(PACKAGE.parent / "conf", tmp_path / "conf")
    _git(tmp_path, "init", "-q")
    _git(tmp_path, "add", "mtpi", "conf")
    _git(tmp_path, "commit", "-q", "-m", "copy")
    started = _git(tmp_path, "rev-parse", "HEAD")
    named = _probe(tmp_path, JOB_PROBE)["commit"]
    assert _git(tmp_path, "rev-parse", "HEAD") != started  # the job did move HEAD
    assert named == started
