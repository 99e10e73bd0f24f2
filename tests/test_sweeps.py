"""A real sweep, shrunk: ``heatmap_mini`` with tiny stores, 2 training steps and 1 short test
episode per job, in a temp folder. It is killed with SIGKILL after its first job, relaunched with
the same command (finishes the rest only; its failing job fails again, the sweep carries on and
exits non-zero), then read back by ``mtpi.analysis`` (a row per job, the statuses, the report's
heatmap). The same sweep through ``hydra/launcher=submitit_local`` runs each job in its own
process. Tiny twins of generalization_mini, ablations_mini and robustness_mini (on the heatmap
sweep's checkpoints) feed the analysis notebooks, each executed on its sweep."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from mtpi.analysis.archive import archive_sweep, sweep_folder
from mtpi.analysis.report import write_report
from mtpi.analysis.sweep import cell_summary, load_sweep
from mtpi.data.store import EpisodeStore
from tests.factories import GRID, env, sweep_command

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    """The sweep, killed after its first finished job and relaunched; (folder, relaunch)."""
    root = tmp_path_factory.mktemp("sweep")
    sweep_dir = root / "heatmap_mini"
    cmd = sweep_command(sweep_dir)
    first = subprocess.Popen(
        cmd, cwd=root, env=env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
        start_new_session=True,
    )  # fmt: skip
    deadline = time.time() + 600
    while not list(sweep_dir.glob("*/results.json")) and time.time() < deadline:
        assert first.poll() is None, "the sweep ended before any job finished"
        time.sleep(0.5)
    os.killpg(first.pid, signal.SIGKILL)  # kill -9, mid-sweep
    first.wait()
    kept = {p.parent.name: p.stat().st_mtime_ns for p in sweep_dir.glob("*/results.json")}
    relaunch = subprocess.run(cmd, cwd=root, env=env(), capture_output=True, text=True, timeout=900)
    return sweep_dir, relaunch, kept


def test_a_relaunched_sweep_finishes_the_missing_jobs_and_reports_failures(sweep):
    sweep_dir, relaunch, kept = sweep
    assert kept, "no job had finished when the sweep was killed"
    assert relaunch.returncode != 0  # the failing jobs make the sweep exit non-zero ...
    jobs = sorted(p.name for p in sweep_dir.iterdir() if (p / ".hydra").is_dir())
    assert len(jobs) == 8  # ... after every job ran
    status = {j: json.loads((sweep_dir / j / "results.json").read_text())["status"] for j in jobs}
    for job, mtime in kept.items():  # finished before the kill: left alone
        assert (sweep_dir / job / "results.json").stat().st_mtime_ns == mtime
    expected = {}
    for j in jobs:
        dp, five, human = "quickstart_dp" in j, "robot_demos=5" in j, "human_demos=2" in j
        expected[j] = "skipped" if dp and human else "failed" if five else "ok"
    assert status == expected
    assert relaunch.stdout.count("already finished") == len(kept)


def test_the_sweep_loads_as_one_row_per_job_with_cells_and_a_report(sweep):
    sweep_dir, _, _ = sweep
    df = load_sweep(sweep_dir)
    assert len(df) == 8 and set(df["method"]) == {"MT-π", "DP"}
    ok = df[df["status"] == "ok"]
    assert len(ok) == 3 and (ok["episodes"] == 1).all()
    assert pd.api.types.is_integer_dtype(df["data.robot_demos"])
    # how human demos are made (the style, a config choice) is blank for a model without them
    done = df[df["status"] == "ok"]
    style = done["style@collect.human.embodiment.style"]
    assert style[human := done["data.human_demos"] > 0].eq("natural").all() and human.any()
    assert style[~human].isna().all() and (~human).any()
    failed = df[df["status"] == "failed"]
    assert failed["error"].str.contains("data.robot_demos=5 with data.val_demos=1 needs 6").all()
    cells = cell_summary(df, ["method", "data.robot_demos", "data.human_demos"])
    assert len(cells) == 6  # DP's skipped human = 2 jobs make no cell
    one = cells[(cells["method"] == "MT-π") & (cells["data.robot_demos"] == 1)]
    assert (one["episodes"] == 1).all() and (one["failed"] == 0).all()
    assert (cells.loc[cells["data.robot_demos"] == 5, "failed"] == 1).all()
    out = write_report(sweep_dir)
    assert (out / "heatmap.png").stat().st_size > 10_000
    summary = (out / "summary.md").read_text()
    assert "3 failed, 3 ok, 2 skipped" in summary


def test_a_moved_sweep_folder_reads_its_own_files(sweep, tmp_path):
    """Copied to another machine for the notebooks: each job reads its own evaluation."""
    sweep_dir, _, _ = sweep
    moved = tmp_path / "elsewhere" / sweep_dir.name
    shutil.copytree(sweep_dir, moved, ignore=shutil.ignore_patterns("*.safetensors"))
    job = next(p.parent.parent for p in sorted(moved.glob("*/eval/results.json")))
    evaluation = json.loads((job / "eval" / "results.json").read_text())
    evaluation["metrics"]["episodes"] *= 3  # the copy differs from the original
    (job / "eval" / "results.json").write_text(json.dumps(evaluation))
    df = load_sweep(moved).set_index("job")
    assert df.loc[str(job), "episodes"] == 3


def test_an_archived_sweep_reads_like_the_sweep_and_notebooks_find_it(sweep, tmp_path, monkeypatch):
    """The committed record of a sweep (no checkpoints) loads to the same rows; a notebook
    reads the sweep where it ran, else the record."""
    sweep_dir, _, _ = sweep
    name = sweep_dir.name
    record = tmp_path / "analysis" / "results" / name
    archive_sweep(sweep_dir, record)
    assert list(sweep_dir.rglob("*.safetensors")) and not list(record.rglob("*.safetensors"))
    for episodes in (False, True):
        ran = load_sweep(sweep_dir, episodes=episodes).drop(columns="job")
        kept = load_sweep(record, episodes=episodes).drop(columns="job")
        pd.testing.assert_frame_equal(ran, kept)
    monkeypatch.delenv("MTPI_SWEEP", raising=False)
    with pytest.raises(FileNotFoundError, match="run `python -m mtpi.run"):
        sweep_folder("not_run", tmp_path)
    assert sweep_folder(name, tmp_path) == record
    shutil.copytree(
        sweep_dir, tmp_path / "multirun" / name, ignore=shutil.ignore_patterns("*.safetensors")
    )
    assert sweep_folder(name, tmp_path) == tmp_path / "multirun" / name
    monkeypatch.setenv("MTPI_SWEEP", str(record))
    assert sweep_folder(name, tmp_path) == record
    with pytest.raises(ValueError, match="inside the sweep"):
        archive_sweep(sweep_dir, sweep_dir / "record")


def two_job_sweep(sweep_dir: Path, *launcher: str) -> subprocess.CompletedProcess:
    """MT-π at robot demos 1, human demos 0 and 2: two real jobs."""
    cmd = [c for c in sweep_command(sweep_dir, *launcher) if c not in GRID]
    cmd += ["experiment=quickstart", "data.robot_demos=1", "data.human_demos=0,2"]
    sweep_dir.parent.mkdir(parents=True, exist_ok=True)
    return subprocess.run(
        cmd, cwd=sweep_dir.parent, env=env(), capture_output=True, text=True, timeout=900
    )


@pytest.mark.slow  # 15-70 s each; the fast suite must stay under 15 min on 2 cores
def test_submitit_local_runs_each_job_in_its_own_process(tmp_path):
    proc = two_job_sweep(tmp_path / "submitit", "hydra/launcher=submitit_local")
    assert proc.returncode == 0, proc.stderr[-3000:]
    df = load_sweep(tmp_path / "submitit")
    assert sorted(df["status"]) == ["ok", "ok"]
    logs = list((tmp_path / "submitit").rglob("*_log.out"))  # submitit's log of each process
    assert len(logs) == 2


@pytest.mark.slow  # 15-70 s each; the fast suite must stay under 15 min on 2 cores
def test_joblib_jobs_side_by_side_share_the_cores(tmp_path):
    from mtpi.core.parallel import available_cores

    proc = two_job_sweep(tmp_path / "joblib", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2")
    assert proc.returncode == 0, proc.stderr[-3000:]
    df = load_sweep(tmp_path / "joblib")
    assert sorted(df["status"]) == ["ok", "ok"]
    assert (df["torch_threads"] == max(1, available_cores() // 2)).all()


def run_tiny(sweep_dir: Path, cmd: list[str]) -> Path:
    sweep_dir.parent.mkdir(parents=True, exist_ok=True)
    proc = subprocess.run(
        cmd, cwd=sweep_dir.parent, env=env(), capture_output=True, text=True, timeout=900
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return sweep_dir


@pytest.fixture(scope="module")
def drawer_cache(tmp_path_factory) -> Path:
    """One data cache for the drawer sweeps (the same tiny stores: collected once)."""
    return tmp_path_factory.mktemp("drawer_cache")


@pytest.fixture(scope="module")
def generalization_sweep(tmp_path_factory, drawer_cache):
    """generalization_mini, tiny: MT-π at human demos 0 and 2, DP (its human = 2 job skipped);
    robot demos push right, human demos both ways, 5 scenes of the test split (the 5th is the
    first whose door is pushed left)."""
    d = tmp_path_factory.mktemp("generalization") / "generalization_mini"
    grid = ["experiment=quickstart,quickstart_dp", "data.human_demos=0,2", "data.robot_demos=1"]
    cmd = sweep_command(
        d, "evaluate.num_episodes=5", name="generalization_mini", grid=grid, cache=drawer_cache
    )
    return run_tiny(d, cmd)


@pytest.fixture(scope="module")
def ablations_sweep(tmp_path_factory, drawer_cache):
    """ablations_mini, tiny: retargeting off, the embodiment mask off and on."""
    d = tmp_path_factory.mktemp("ablations") / "ablations_mini"
    grid = ["loss=diffusion", "retarget=off", "data.mask_embodiment=false,true"]
    cmd = sweep_command(d, "data.robot_demos=1", "data.human_demos=2", "evaluate.num_episodes=4",
                        name="ablations_mini", grid=grid, cache=drawer_cache)  # fmt: skip
    return run_tiny(d, cmd)


@pytest.fixture(scope="module")
def robustness_sweep(sweep):
    """robustness_mini, tiny: the heatmap sweep's MT-π and DP checkpoints (1 robot demo, no
    human demos), unchanged and with the cameras moved, 2 test scenes each."""
    sweep_dir, _, _ = sweep
    ckpts = sorted(
        sweep_dir.glob("data.human_demos=0,data.robot_demos=1,*/train/checkpoints/last.safetensors")
    )
    assert len(ckpts) == 2
    d = sweep_dir.parent / "robustness_mini"
    cmd = [
        sys.executable, "-m", "mtpi.eval", "--config-dir", str(ROOT / "sweeps"),
        "--config-name", "robustness_mini", "checkpoint=" + ",".join(f"'{c}'" for c in ckpts),
        "perturb=none,cameras", "num_episodes=2", "max_steps=16", "workers=1",
        "camera.width=48", "camera.height=48", f"hydra.sweep.dir={d}",
    ]  # fmt: skip
    return run_tiny(d, cmd)


def test_robustness_jobs_evaluate_each_checkpoint_under_each_perturbation(robustness_sweep):
    df = load_sweep(robustness_sweep, episodes=True)
    assert sorted(set(zip(df["method"], df["perturb"], strict=True))) == [
        ("DP", "cameras"), ("DP", "none"), ("MT-π", "cameras"), ("MT-π", "none"),
    ]  # fmt: skip
    moved = df[df["perturb"] == "cameras"]
    assert (moved["cam_left_eye_shift_m"] > 0).all()
    # every policy meets the same perturbed scenes
    by_method = moved.groupby("method")["cam_left_eye_shift_m"].apply(tuple)
    assert by_method["DP"] == by_method["MT-π"]


def test_generalization_splits_the_test_scenes_by_direction(generalization_sweep):
    df = load_sweep(generalization_sweep, episodes=True)
    ok = df[df["status"] == "ok"]
    assert set(ok["direction"]) == {"left", "right"}
    jobs = load_sweep(generalization_sweep)
    assert sorted(jobs["status"]) == ["ok", "ok", "ok", "skipped"]
    assert set(ok["split"]) == {"test"}  # a reported sweep runs the held-out scenes
    # each job's record counts the directions its training demos push, as the stores hold them
    trained = jobs[jobs["status"] == "ok"]
    assert (trained["robot_direction_right"] == 1).all()  # 1 robot demo, pushing right
    assert "robot_direction_left" not in trained
    hr = trained[trained["data.human_demos"] == 2].iloc[0]
    human = json.loads((Path(hr["job"]) / "results.json").read_text())["train"]["data"]["human"]
    store = EpisodeStore.open(human["store"])  # the store it trained on
    stored = [store.read_attrs(i).task_info["direction"] for i in human["train_episodes"]]
    prefix = "human_direction_"
    counted = {c.removeprefix(prefix): hr[c] for c in hr.index if c.startswith(prefix)}
    assert {d: n for d, n in counted.items() if pd.notna(n)} == {d: stored.count(d) for d in stored}


NOTEBOOK_SWEEPS = {
    "heatmap": "sweep",
    "generalization": "generalization_sweep",
    "ablations": "ablations_sweep",
    "robustness": "robustness_sweep",
}


def test_every_notebook_has_its_sweep():
    assert {p.stem for p in (ROOT / "analysis").glob("*.ipynb")} == set(NOTEBOOK_SWEEPS)


@pytest.mark.parametrize(
    "notebook",
    [
        # ablations: its sweep is built for this test alone (~30 s); the notebook still runs
        # from its record in the fast suite (test_analysis.py)
        pytest.param(n, marks=pytest.mark.slow) if n == "ablations" else n
        for n in sorted(NOTEBOOK_SWEEPS)
    ],
)
def test_each_analysis_notebook_runs_on_its_sweep(request, notebook, monkeypatch):
    import nbformat
    from nbclient import NotebookClient

    made = request.getfixturevalue(NOTEBOOK_SWEEPS[notebook])
    sweep_dir = made[0] if isinstance(made, tuple) else made
    monkeypatch.setenv("MTPI_SWEEP", str(sweep_dir))  # the kernel inherits it
    notebook = ROOT / "analysis" / f"{notebook}.ipynb"
    nb = nbformat.read(notebook, as_version=4)
    NotebookClient(
        nb, timeout=300, resources={"metadata": {"path": str(notebook.parent)}}
    ).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]
    assert not [o for o in outputs if o.get("output_type") == "error"]
    assert any("image/png" in o.get("data", {}) for o in outputs)  # the figure was drawn
