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


def test_bench_cell_times_each_stage_of_a_real_cell(stores, tmp_path, capsys):
    rows = tiny_cell(stores, tmp_path)
    out = capsys.readouterr().out
    assert re.search(r"this checkout: train [\d.]+ s \(\d+ samples/s\) \| eval [\d.]+ s", out), out
    r = rows["this checkout"]
    assert r["episodes"] == 1 and r["code"]["path"] == str(Path(mtpi.__file__).resolve().parent)
    # the stages' CPU time (recorded by mtpi.run) lies within the process tree's, which the
    # benchmark measures from outside
    stages = r["stage_core_s"]
    assert stages["train"] > 0 and stages["eval"] > 0
    assert sum(stages.values()) <= r["core_s"] + 0.5
    assert r["samples_per_s"] > 0 and r["eval_steps_per_s"] > 0 and r["wall_s"] >= r["train_s"]


@pytest.mark.slow  # two tiny cells, one of them in a git worktree (~1 min)
def test_bench_cell_against_a_revision_runs_that_code(stores, tmp_path, capsys):
    rows = tiny_cell(stores, tmp_path, "--against=HEAD")
    out = capsys.readouterr().out
    assert "this checkout / HEAD: core-s" in out
    assert rows["HEAD"]["code"]["path"].startswith(str(tmp_path / "bench" / "against"))
    assert rows["HEAD"]["episodes"] == rows["this checkout"]["episodes"] == 1
