"""Every kept checkpoint of a run evaluated in closed loop (``mtpi.studies.along_training``):
through ``python -m mtpi.eval`` on the checkpoint of each step, resumed, tabulated per step."""

from __future__ import annotations

import re
import sys

import pytest

from mtpi.core.records import read_record
from mtpi.studies import along_training
from mtpi.training import pipeline
from tests.cli import run_cli
from tests.factories import smoke_train_config as config

STORE_EPISODES = (3, 4)  # robot, human lift episodes of the `stores` fixture (conftest)


def test_each_kept_checkpoint_is_evaluated_once_and_tabulated_by_step(
    stores, tmp_path, capsys, monkeypatch
):
    # each `python -m mtpi.eval ...` the study runs, run by the entry point in this process
    # (the same command line, without a new interpreter's 5-10 s of imports)
    def in_process(command):
        assert command[:2] == [sys.executable, "-m"]
        done = run_cli(command[2], *command[3:])
        print(done.stdout, done.stderr[-2000:])
        return done.returncode

    monkeypatch.setattr(along_training, "run_command", in_process)
    tiny = ["trainer.steps=2", "trainer.keep_every=1", "trainer.val_every=0", "retarget.epochs=2"]
    pipeline.train(config(stores, tmp_path / "train", *tiny))
    run = tmp_path / "sweep" / "human=3,seed=0" / "train"  # a sweep job's folder, = and , in it
    run.parent.mkdir(parents=True)
    (tmp_path / "train").rename(run)
    argv = [str(tmp_path / "sweep"), "--out", str(tmp_path / "record"), "--by", "task"]
    argv += ["--", "num_episodes=1", "max_steps=2", "workers=1"]
    along_training.main(argv)
    ran = capsys.readouterr().out
    assert ran.count("human=3,seed=0/train step ") == 2  # steps 1 and 2, each one evaluation
    for step in (1, 2):
        kept = f"{run}/checkpoints/step_{step:06d}.safetensors"
        record = read_record(
            tmp_path / "record" / run.parent.name / "train" / f"step_{step:06d}" / "results.json"
        )
        assert f"checkpoint='{kept}'" in record["overrides"]
        assert record["metrics"]["num_episodes"] == 1 and record["metrics"]["task"] == "lift"
    table = (tmp_path / "record" / "table.md").read_text()
    lines = [line for line in table.splitlines() if line.startswith("|")]
    assert lines[0] == "| job | task | step 1 | step 2 |" and len(lines) == 3
    assert re.fullmatch(
        r"\| human=3,seed=0/train \| lift( \| \d+% \[\d+, \d+\] \([01]/1\)){2} \|", lines[2]
    )

    along_training.main(argv)  # finished: nothing evaluated again, the same table
    again = capsys.readouterr().out
    assert "step 1:" not in again and (tmp_path / "record" / "table.md").read_text() == table


def test_a_folder_without_kept_checkpoints_is_one_line_and_exit_2(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        along_training.main([str(tmp_path)])
    assert e.value.code == 2
    assert "trainer.keep_every=N" in capsys.readouterr().err
