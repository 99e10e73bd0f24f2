"""The collection CLI end to end: create, resume, refuse bad inputs, parallel workers.

Each test runs ``python -m mtpi.collect`` in a subprocess, with the Hydra run dir in a temp dir.
One two-episode lift/robot store is collected per module and copied by the tests that need it.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mtpi.core.seeds import episode_seed
from mtpi.data.store import EpisodeStore
from tests.cli import run_cli

TIMEOUT_S = 300


def run_collect(cwd: Path, run_dir: Path, *overrides: str) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env.setdefault("MUJOCO_GL", "egl")
    return subprocess.run(
        [sys.executable, "-m", "mtpi.collect", *overrides, f"hydra.run.dir={run_dir}"],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
        timeout=TIMEOUT_S,
    )


def collect_here(cwd: Path, run_dir: Path, *overrides: str):
    """``run_collect`` in this process (the slow multi-process tests keep the subprocess)."""
    return run_cli("mtpi.collect", *overrides, f"hydra.run.dir={run_dir}", cwd=cwd)


def tree_checksum(path: Path) -> str:
    """sha256 over the relative paths and contents of every file under ``path`` (or of a file)."""
    h = hashlib.sha256()
    if path.is_file():
        h.update(path.read_bytes())
        return h.hexdigest()
    for p in sorted(path.rglob("*")):
        h.update(p.relative_to(path).as_posix().encode() + b"\0")
        if p.is_file():
            h.update(p.read_bytes())
        h.update(b"\1")
    return h.hexdigest()


def describe(proc: subprocess.CompletedProcess) -> str:
    return f"exit {proc.returncode}\n--- stdout\n{proc.stdout[-3000:]}\n--- stderr\n{proc.stderr[-3000:]}"


def read_all(path: Path) -> dict[int, dict[str, np.ndarray]]:
    store = EpisodeStore.open(path)
    return {i: store.read_episode(i).arrays for i in store.episode_indices()}


@pytest.fixture(scope="module")
def base(tmp_path_factory):
    """A lift/robot store with 2 episodes, collected by the CLI."""
    root = tmp_path_factory.mktemp("collect_base")
    proc = collect_here(
        root,
        root / "run",
        "task=lift",
        "embodiment=robot",
        "num_episodes=2",
        "seed=0",
        f"out={root / 'store'}",
    )
    return root, proc


@pytest.fixture
def store_copy(base, tmp_path):
    root, proc = base
    assert proc.returncode == 0, describe(proc)
    dst = tmp_path / "store"
    shutil.copytree(root / "store", dst)
    return dst


def test_collect_creates_store(base):
    root, proc = base
    assert proc.returncode == 0, describe(proc)
    store = EpisodeStore.open(root / "store", task="lift", embodiment="robot")
    assert store.episode_indices() == [0, 1]
    for i in (0, 1):
        attrs = store.read_attrs(i)
        assert attrs.task == "lift" and attrs.embodiment == "robot" and attrs.success
        assert attrs.seed == episode_seed(0, "robot", i, attrs.attempts - 1)
        kp = store.read_array(i, "views/cam_left/keypoints")[...]
        assert kp.shape == (attrs.length, 5, 2) and np.isfinite(kp).mean() > 0.9
    result = json.loads((root / "run" / "results.json").read_text())
    assert result["status"] == "ok"
    m = result["metrics"]
    assert (m["requested"], m["collected"], m["in_store"], m["already_present"]) == (2, 2, 2, 0)
    assert m["failed_episodes"] == [] and m["mean_length_frames"] > 10
    # the summary's agreement is the stored labels' agreement with the simulator's contact truth
    agree = [
        np.mean(
            [
                np.mean(
                    store.read_array(i, f"views/{v}/grasp")[...]
                    == store.read_array(i, "truth/contact")[...]
                )
                for v in store.read_attrs(i).views
            ]
        )
        for i in (0, 1)
    ]
    assert m["grasp_label_agreement"] == pytest.approx(float(np.mean(agree)), abs=1e-12)
    assert "out=" + str(root / "store") in result["overrides"]
    assert "2 collected now, 2 in store" in proc.stdout


def test_collect_resumes_without_touching_existing_episodes(store_copy, tmp_path):
    before = {name: tree_checksum(store_copy / name) for name in ("ep_000000", "ep_000001")}
    proc = collect_here(
        tmp_path,
        tmp_path / "run",
        "task=lift",
        "embodiment=robot",
        "num_episodes=3",
        "seed=0",
        f"out={store_copy}",
    )
    assert proc.returncode == 0, describe(proc)
    store = EpisodeStore.open(store_copy, task="lift", embodiment="robot")
    assert store.episode_indices() == [0, 1, 2]
    assert "1 collected now, 3 in store" in proc.stdout
    m = json.loads((tmp_path / "run" / "results.json").read_text())["metrics"]
    assert (m["collected"], m["already_present"], m["in_store"]) == (1, 2, 3)
    after = {name: tree_checksum(store_copy / name) for name in before}
    assert after == before
    assert store.read_attrs(2).seed == episode_seed(0, "robot", 2, store.read_attrs(2).attempts - 1)
    assert not (store_copy / ".staging").exists() or not any((store_copy / ".staging").iterdir())


def assert_one_line_error(proc: subprocess.CompletedProcess, *words: str) -> None:
    assert proc.returncode == 2, describe(proc)
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert lines, describe(proc)
    assert lines[-1].startswith("error: "), describe(proc)
    assert sum(line.startswith("error:") for line in lines) == 1, describe(proc)
    assert "Traceback" not in proc.stderr, describe(proc)
    for word in words:
        assert word in lines[-1], (word, lines[-1])


@pytest.mark.parametrize(
    ("case", "overrides", "words"),
    [
        ("embodiment", ["task=lift", "embodiment=human"], ["embodiment", "'robot'", "'human'"]),
        ("task", ["task=serve", "embodiment=robot"], ["task", "'lift'", "'serve'"]),
        (
            "direction",
            ["task=drawer", "task.direction=up", "embodiment=robot"],
            ["direction", "'up'"],
        ),
    ],
)
def test_bad_inputs_leave_store_unchanged(store_copy, tmp_path, case, overrides, words):
    before = tree_checksum(store_copy)
    run_dir = tmp_path / "run"
    proc = collect_here(tmp_path, run_dir, *overrides, "num_episodes=3", f"out={store_copy}")
    assert_one_line_error(proc, *words)
    assert tree_checksum(store_copy) == before
    assert not (run_dir / "results.json").exists()


def test_out_is_a_regular_file(tmp_path):
    target = tmp_path / "not_a_store.txt"
    target.write_text("keep me\n")
    before = tree_checksum(tmp_path)
    run_dir = tmp_path.parent / f"{tmp_path.name}_run"
    proc = collect_here(
        tmp_path, run_dir, "task=lift", "embodiment=robot", "num_episodes=1", f"out={target}"
    )
    assert_one_line_error(proc, "file", str(target))
    assert target.read_text() == "keep me\n"
    assert tree_checksum(tmp_path) == before  # no sibling temp dirs left behind either


def test_typo_in_key_fails(store_copy, tmp_path):
    before = tree_checksum(store_copy)
    proc = collect_here(
        tmp_path,
        tmp_path / "run",
        "task=lift",
        "embodiment=robot",
        "num_episode=3",
        f"out={store_copy}",
    )
    assert proc.returncode != 0, describe(proc)
    assert "num_episode" in proc.stderr
    assert tree_checksum(store_copy) == before


def test_missing_out_fails(tmp_path):
    proc = collect_here(
        tmp_path, tmp_path / "run", "task=lift", "embodiment=robot", "num_episodes=1"
    )
    assert proc.returncode != 0, describe(proc)
    assert "out" in proc.stderr
    assert not list(tmp_path.rglob(".zgroup"))  # no store created anywhere
    assert not (tmp_path / "run" / "results.json").exists()


@pytest.mark.slow  # 15-70 s each; the fast suite must stay under 15 min on 2 cores
def test_workers_give_the_same_episodes(tmp_path):
    stores = {}
    for workers in (1, 2):
        out = tmp_path / f"store_w{workers}"
        proc = run_collect(
            tmp_path,
            tmp_path / f"run_w{workers}",
            "task=lift",
            "embodiment=human",
            "num_episodes=2",
            "seed=3",
            f"workers={workers}",
            f"out={out}",
        )
        assert proc.returncode == 0, describe(proc)
        m = json.loads((tmp_path / f"run_w{workers}" / "results.json").read_text())["metrics"]
        assert m["workers"] == workers and m["collected"] == 2
        stores[workers] = read_all(out)
    one, two = stores[1], stores[2]
    assert sorted(one) == sorted(two) == [0, 1]
    for i in one:
        assert set(one[i]) == set(two[i])
        for key in sorted(one[i]):
            assert np.array_equal(
                one[i][key], two[i][key], equal_nan=one[i][key].dtype.kind == "f"
            ), (i, key)
        # the two episodes are different scenes
    assert not np.array_equal(one[0]["truth/keypoints_3d"][:5], one[1]["truth/keypoints_3d"][:5])
    a1, a2 = EpisodeStore.open(tmp_path / "store_w1"), EpisodeStore.open(tmp_path / "store_w2")
    for i in (0, 1):
        assert a1.read_attrs(i) == a2.read_attrs(i)


@pytest.mark.slow  # 15-70 s each; the fast suite must stay under 15 min on 2 cores
def test_two_processes_filling_one_store_collect_each_episode_once(tmp_path):
    """Two jobs of a sweep asking for the same cached store at once: one collects, the other
    waits on the lock and finds the episodes there."""
    out = tmp_path / "shared"
    args = ("task=lift", "embodiment=human", "num_episodes=2", "seed=5", f"out={out}")
    env = dict(os.environ, MUJOCO_GL=os.environ.get("MUJOCO_GL", "egl"))
    procs = [
        subprocess.Popen(
            [sys.executable, "-m", "mtpi.collect", *args, f"hydra.run.dir={tmp_path / f'r{j}'}"],
            cwd=tmp_path,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for j in (0, 1)
    ]
    for p in procs:
        _, err = p.communicate(timeout=TIMEOUT_S)
        assert p.returncode == 0, err[-2000:]
    metrics = [
        json.loads((tmp_path / f"r{j}" / "results.json").read_text())["metrics"] for j in (0, 1)
    ]
    assert sorted(m["collected"] for m in metrics) == [0, 2]  # collected once, found once
    assert sorted(m["already_present"] for m in metrics) == [0, 2]
    assert EpisodeStore.open(out).episode_indices() == [0, 1]


def test_run_stores_are_keyed_by_what_they_hold():
    from hydra import compose, initialize_config_dir

    from mtpi.config import register

    register()
    conf = str(Path(__file__).resolve().parents[1] / "conf")

    def paths(*overrides):
        with initialize_config_dir(config_dir=conf, version_base="1.3"):
            c = compose("run", overrides=["out=x", "task=drawer", *overrides])
        assert c.collect.robot.out == c.data.robot_path  # what is collected is what trains
        return c.data.robot_path, c.data.human_path

    robot, human = paths()
    assert robot.startswith("data/cache/drawer/robot_25x_seed0_") and "human_100x_seed0" in human
    assert paths() == (robot, human)  # deterministic
    right = paths("task.direction=right")  # both embodiments push right
    assert right[0] != robot and right[1] != human
    split = paths("task.direction=right", "collect.human.task.direction=both")  # generalization
    assert split == (right[0], human)
    assert paths("collect.robot.num_episodes=52")[0].startswith("data/cache/drawer/robot_52x")
    assert paths("collect.robot.seed=1")[0] != robot
    moved = paths("collect.robot.record.camera.width=64")  # the human store follows the robot's
    assert moved[0] != robot and moved[1] != human
    assert paths("cache_dir=/scratch/c")[0].startswith("/scratch/c/drawer/")
