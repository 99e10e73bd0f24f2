"""The benchmark commands run on the current code (figures aside): a tiny training benchmark
on real stores and the control benchmark."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

import mtpi
from mtpi.bench import control as bench_control
from mtpi.bench import train as bench_train

STORE_EPISODES = (2, 3)  # robot, human lift episodes of the `stores` fixture (conftest)


def test_bench_train_prints_both_rates_and_their_ratio(stores, capsys):
    bench_train.main(
        [
            "--steps=2",
            "--rounds=1",
            f"data.robot_path={stores / 'robot'}",
            f"data.human_path={stores / 'human'}",
        ]
    )
    out = capsys.readouterr().out
    m = re.search(r"bare model (\d+) samples/s \| trainer (\d+) samples/s \| ratio ([\d.]+)", out)
    assert m is not None, out
    assert int(m[1]) > 0 and int(m[2]) > 0


def test_bench_control_prints_plan_times(capsys):
    bench_control.main(["--repeats=5"])
    assert "ms" in capsys.readouterr().out


def tiny_cell(stores, tmp_path, *args: str) -> dict:
    """The cell benchmark on seconds of everything: lift on the module's stores (2 robot + 2 of
    the 3 human demos at 64 px: the retargeter needs 2 episodes), 2 training steps, one
    32-step test episode."""
    from mtpi.bench import cell as bench_cell

    bench_cell.main(
        [
            "--tiny",
            "--task=lift",
            "--robot=2",
            "--human=2",
            f"--out={tmp_path / 'bench'}",
            *args,
            f"data.robot_path={stores / 'robot'}",
            f"data.human_path={stores / 'human'}",
            "collect.robot.record.camera.width=64",  # as the stores were recorded
            "collect.robot.record.camera.height=64",
        ]
    )
    record = json.loads((tmp_path / "bench" / "bench_cell.json").read_text())
    assert record["command"][:3] == ["python", "-m", "mtpi.bench.cell"] and record["machine"]
    return record["rows"]


def test_bench_cell_times_each_stage_of_real_cells_side_by_side(stores, tmp_path, capsys):
    """--seeds 0,1 --jobs 2: two cells at once, each training on its share of the cores (the
    share hydra/launcher=joblib gives), each with its own seed, stages and core-seconds."""
    from mtpi.core.parallel import available_cores

    rows = tiny_cell(stores, tmp_path, "--seeds=0,1", "--jobs=2")
    out = capsys.readouterr().out
    assert re.search(
        r"this checkout seed 1: train [\d.]+ s \(\d+ samples/s\) \| eval [\d.]+ s", out
    )
    assert set(rows) == {"this checkout seed 0", "this checkout seed 1"}
    for s in (0, 1):
        r = rows[f"this checkout seed {s}"]
        assert r["episodes"] == 1 and r["code"]["path"] == str(Path(mtpi.__file__).resolve().parent)
        assert r["torch_threads"] == max(1, available_cores() // 2)
        # side by side, a cell's core-s are its own stages' (recorded by mtpi.run)
        assert r["stage_core_s"]["train"] > 0 and r["stage_core_s"]["eval"] > 0
        assert r["core_s"] == pytest.approx(sum(r["stage_core_s"].values()))
        assert r["wall_s"] >= r["train_s"]
        run = json.loads((tmp_path / "bench" / f"run0_seed{s}" / "results.json").read_text())
        assert f"seed={s}" in run["overrides"]
    record = json.loads((tmp_path / "bench" / "bench_cell.json").read_text())
    assert record["seeds"] == [0, 1] and record["summary"]["this checkout"]["jobs"] == 2


def test_behaviours_differ_exactly_where_a_metric_or_an_episode_does():
    """--same's comparison: equal trees are the same; a changed loss, a missing key or one more
    episode is named by its path; timings never count."""
    from mtpi.bench.cell import differences

    a = {
        "train_log": [{"step": 1, "train/total": 0.5}],
        "episodes": [{"index": 0, "success": True, "trace": [{"grip_pos": [0.1, 0.2]}]}],
    }
    b = json.loads(json.dumps(a))
    assert differences(a, b) == []
    b["train_log"][0]["train/total"] = 0.5000001
    b["episodes"][0]["trace"][0]["grip_pos"][1] = 0.3
    assert differences(a, b) == [
        "/episodes[0]/trace[0]/grip_pos[1]: 0.2 != 0.3",
        "/train_log[0]/train/total: 0.5 != 0.5000001",
    ]
    b = json.loads(json.dumps(a))
    b["episodes"].append({"index": 1})
    del b["train_log"][0]["step"]
    assert differences(a, b) == [
        "/episodes: 1 items != 2",
        "/train_log[0]/step: only in the first",
    ]


@pytest.mark.slow  # two tiny cells, one of them in a git worktree (~1 min)
def test_bench_cell_against_a_revision_runs_that_code(stores, tmp_path, capsys):
    """Against HEAD (the code under test, in CI's clean clone) the cells behave the same: the
    same training log, records and closed-loop episodes step by step."""
    rows = tiny_cell(stores, tmp_path, "--against=HEAD", "--same", "evaluate.trace=true")
    out = capsys.readouterr().out
    assert "this checkout / HEAD: core-s per cell" in out
    assert "seed 0: this checkout and HEAD behave the same" in out
    ref, new = rows["HEAD seed 0"], rows["this checkout seed 0"]
    assert ref["code"]["path"].startswith(str(tmp_path / "bench" / "against"))
    assert ref["episodes"] == new["episodes"] == 1
    # one cell at a time: the stages' CPU time (recorded by mtpi.run) lies within the process
    # tree's, which the benchmark measures from outside
    assert sum(new["stage_core_s"].values()) <= new["core_s"] + 0.5
