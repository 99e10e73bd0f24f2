"""The benchmark commands run on the current code (figures aside): a tiny training benchmark
on real stores and the control benchmark."""

from __future__ import annotations

import re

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
