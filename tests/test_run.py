"""``mtpi.run`` end to end on a tiny budget, and the train CLI's one-line errors."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import cv2
import pytest
import torch

from tests.cli import run_cli

ROOT = Path(__file__).resolve().parents[1]


def cli(module: str, cwd: Path, *overrides: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    return subprocess.run(
        [sys.executable, "-m", module, *overrides],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )


def in_process(module: str, cwd: Path, *overrides: str):
    return run_cli(module, *overrides, cwd=cwd)


@pytest.mark.slow  # 15-70 s each; the fast suite must stay under 15 min on 2 cores
def test_run_collects_trains_evaluates_and_reports(tmp_path):
    out = tmp_path / "run"
    proc = cli(
        "mtpi.run",
        tmp_path,
        "experiment=quickstart",
        f"out={out}",
        f"data.robot_path={tmp_path / 'robot'}",
        f"data.human_path={tmp_path / 'human'}",
        "collect.robot.num_episodes=3",
        "collect.human.num_episodes=3",
        "data.val_demos=1",  # the retargeter trains on the other 2 human demos
        "collect.robot.record.camera.width=64",
        "collect.robot.record.camera.height=64",
        "trainer.steps=20",
        "trainer.val_every=0",
        "retarget.epochs=5",
        "evaluate.num_episodes=1",
        "evaluate.workers=1",
        "evaluate.max_steps=40",
        "progress=false",
        "trainer.progress=false",
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    result = json.loads((out / "results.json").read_text())
    assert result["status"] == "ok"
    assert result["collect"]["robot"]["in_store"] == 3 and result["train"]["steps"] == 20
    episodes = json.loads((out / "eval" / "results.json").read_text())["metrics"]["episodes"]
    # 20 training steps cannot lift the cube in 40 control steps: the one test scene fails by
    # timeout, and the run's figure is that episode's, not a number from elsewhere
    assert [(e["success"], e["length_steps"]) for e in episodes] == [(False, 40)]
    assert result["metrics"]["success_rate"] == 0.0
    report = (out / "report.md").read_text()
    assert "**0%** (0/1 test scenes" in report
    assert f"failures: {episodes[0]['outcome']} 1 " in report  # why it failed, from the simulator
    assert "control=topdown`" in report  # the command to evaluate again names the control used
    diag = json.loads((out / "train" / "results.json").read_text())["diagnostics"]
    assert diag["last_train_row"]["grad/diffusion"] > 0 and diag["alarms"] == []
    picture = cv2.imread(str(out / "eval" / "plans.png"))
    assert picture is not None and picture.shape[1] > picture.shape[0] / 4  # two views side by side
    assert "Closed-loop success" in (out / "report.md").read_text()
    # relaunching a finished run with resume=true (as a resumed sweep does) changes nothing
    before = (out / "results.json").read_bytes()
    proc = cli("mtpi.run", tmp_path, "experiment=quickstart", f"out={out}", "resume=true")
    assert proc.returncode == 0 and "already finished" in proc.stdout, proc.stderr[-2000:]
    assert (out / "results.json").read_bytes() == before
    # a second run finds the data and collects nothing more
    proc = cli(
        "mtpi.run",
        tmp_path,
        "experiment=quickstart",
        f"out={tmp_path / 'run2'}",
        f"data.robot_path={tmp_path / 'robot'}",
        f"data.human_path={tmp_path / 'human'}",
        "collect.robot.num_episodes=3",
        "collect.human.num_episodes=3",
        "trainer.steps=2",
        "retarget=off",  # the report without a retargeter
        "evaluate.num_episodes=1",
        "evaluate.max_steps=20",
        "progress=false",
        "trainer.progress=false",
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Retargeter: off" in (tmp_path / "run2" / "report.md").read_text()
    again = json.loads((tmp_path / "run2" / "results.json").read_text())
    assert (
        again["collect"]["robot"]["collected"] == 0 and again["collect"]["human"]["collected"] == 0
    )


def test_train_cli_bad_input_is_one_line(tmp_path):
    proc = in_process(
        "mtpi.train",
        tmp_path,
        "experiment=smoke",
        f"data.robot_path={tmp_path / 'missing'}",
        f"out={tmp_path / 'out'}",
    )
    assert proc.returncode == 2
    lines = [ln for ln in proc.stderr.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1 and "missing" in lines[0], proc.stderr[-2000:]
    proc = in_process(
        "mtpi.train", tmp_path, "experiment=smoke", "trainer.stepz=3", f"out={tmp_path}"
    )
    assert proc.returncode != 0 and "stepz" in proc.stderr  # a typo'd key fails loudly


@pytest.mark.parametrize(
    "override, words",
    [
        ("data.horizon=7", "horizon T=7 must be divisible by 2"),
        ("trainer.lr=-1", "trainer.lr must be > 0"),
        ("data.image_size=0", "data.image_size must be >= 16"),
        ("task.direction=up", "task.direction must be left, right, both or alternate"),
        ("seed=-5", "seed must be a non-negative integer"),
        pytest.param(
            "trainer.device=cuda",
            "torch sees no CUDA device",
            marks=pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has a GPU"),
        ),
        ("trainer.device=tpu9", "trainer.device=tpu9 is not a device"),
        ("+trainer.stepz=3", "trainer.stepz: trainer has no key 'stepz' (its keys: steps, "),
        (
            "+policy.encoder.weights_path=/x",  # a key of a part: small_cnn's own arguments
            "policy.encoder.weights_path is not an argument of small_cnn (its arguments: "
            "channels, out_dim, pool)",
        ),
    ],
)
def test_train_bad_values_fail_before_anything_is_read_or_written(tmp_path, override, words):
    """Checked when the config is composed: a one-line error, exit 2, no run directory (the
    data paths do not even exist: nothing was read)."""
    out = tmp_path / "out"
    proc = in_process(
        "mtpi.train",
        tmp_path,
        "experiment=smoke",
        f"data.robot_path={tmp_path / 'missing'}",
        f"out={out}",
        override,
    )
    assert proc.returncode == 2, proc.stderr[-2000:]
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith("error:") and words in last and "Traceback" not in proc.stderr
    assert not out.exists()


def test_unknown_experiment_preset_fails_and_lists_the_presets(tmp_path):
    """A typo in a preset name must not start the default paper-sized run."""
    proc = in_process("mtpi.run", tmp_path, "experiment=quikstart")
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines() == [
        "error: experiment=quikstart: experiment has no option 'quikstart' (its options: "
        "cpu_budget, paper, paper_act, paper_dp, quickstart, quickstart_act, quickstart_dp, smoke)"
    ]
    assert list(tmp_path.iterdir()) == []  # nothing collected, no outputs/


STYLES = "(NAME: matched, natural, robot)"


@pytest.mark.parametrize(
    "module, overrides, line",
    [
        ("mtpi.train", ["task=nope"], "task=nope: task has no option 'nope' (its options: "
         "drawer, lift, serve)"),
        ("mtpi.collect", ["embodiment=nope"], "embodiment=nope: embodiment has no option 'nope' "
         "(its options: human, robot)"),
        ("mtpi.eval", ["policy=nope"], "policy=nope: policy has no option 'nope' (its options: "
         "act, dp, mtpi, oracle)"),
        ("mtpi.train", ["trainer.stepz=3"], "trainer.stepz=3: trainer has no key 'stepz' (its "
         "keys: steps, batch_size, lr, "),
        ("mtpi.train", ["experiment=quickstart", "policy=act"], "conf/experiment/quickstart.yaml "
         "sets policy.feature_dim: policy has no key 'feature_dim' (its keys: _target_, cameras, "),
        ("mtpi.eval", ["policy.noise_px=2"], "policy.noise_px=2: policy has no key 'noise_px' "
         "(its keys: none; give policy=NAME first, NAME: act, dp, mtpi, oracle)"),
        ("mtpi.train", ["-m", "trainer.stepz=1,2"], "trainer.stepz=1: trainer has no key 'stepz'"),
        ("mtpi.run", ["-m", "experiment=smoke,quikstart"], "experiment=quikstart: experiment "
         "has no option 'quikstart' (its options: cpu_budget, "),
        ("mtpi.run", ["--config-dir", str(ROOT / "sweeps"), "--config-name", "heatmap_mni", "-m"],
         "--config-name heatmap_mni: no such config (the configs: ablations, "),
        ("mtpi.train", ["-m", "hydra/launcher=nope"], "hydra/launcher=nope: hydra/launcher has "
         "no option 'nope' (its options: basic, joblib, slurm, "),
        ("mtpi.collect", ["style=nope"], "style=nope: this command has no group style at the "
         f"top; give style@embodiment.style=NAME {STYLES}"),
        ("mtpi.run", ["style=nope"], "style=nope: this command has no group style at the top; "
         "give style@collect.human.embodiment.style=NAME or "
         f"style@collect.robot.embodiment.style=NAME {STYLES}"),
        ("mtpi.run", ["style@collect.human.embodiment.style=nope"], "style=nope: style has no "
         "option 'nope' (its options: matched, natural, robot)"),
    ],
)  # fmt: skip
def test_hydras_own_errors_are_one_line_naming_the_choices(tmp_path, module, overrides, line):
    """An unknown option, key or group on the command line (a sweep's too): one line, exit 2,
    and nothing run: no store, no results, only what Hydra itself records of the command."""
    args = [*overrides, f"hydra.run.dir={tmp_path}/run", f"hydra.sweep.dir={tmp_path}/sweep"]
    out = [] if module == "mtpi.eval" else [f"out={tmp_path}/out"]  # eval writes the run dir
    proc = in_process(module, tmp_path, *args, *out)
    err = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(err) == 1, proc.stderr[-2000:]
    assert err[0].startswith(f"error: {line}"), err
    hydras = {"multirun.yaml", "config.yaml", "hydra.yaml", "overrides.yaml", f"{module[5:]}.log"}
    assert {p.name for p in tmp_path.rglob("*") if p.is_file()} <= hydras  # its records only


def test_a_typo_in_a_sweep_files_parameters_is_one_line(tmp_path):
    """``hydra.sweeper.params`` of a sweep file naming a key the config has not: one line."""
    (tmp_path / "typo.yaml").write_text(
        "defaults: [run, _self_]\nhydra:\n  sweeper:\n    params:\n      trainer.stepz: 1,2\n"
    )
    args = ["--config-dir", str(tmp_path), "--config-name", "typo", "-m"]
    proc = in_process("mtpi.run", tmp_path, *args, f"hydra.sweep.dir={tmp_path}/sweep")
    err = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(err) == 1, proc.stderr[-2000:]
    assert err[0].startswith("error: trainer.stepz=1: trainer has no key 'stepz' (its keys: ")
    assert not list((tmp_path / "sweep").glob("0"))  # no job ran


@pytest.mark.parametrize("override", ["+evaluate.policy.noise_px=2", "evaluate.checkpoint=x"])
def test_run_refuses_an_evaluate_policy_it_would_ignore(tmp_path, override):
    """mtpi.run evaluates the policy it trains: ``+evaluate.policy.X=...`` or another
    checkpoint is refused with one line naming it, exit 2, before anything is collected."""
    proc = in_process("mtpi.run", tmp_path, "experiment=smoke", f"out={tmp_path / 'out'}", override)
    err = proc.stderr.strip().splitlines()
    assert proc.returncode == 2 and len(err) == 1, proc.stderr[-2000:]
    assert err[0].startswith(f"error: {override} has no effect in mtpi.run"), err
    assert not (tmp_path / "data").exists() and not (tmp_path / "out").exists()  # nothing ran


def test_a_human_free_twin_is_skipped_before_anything_is_collected(tmp_path):
    """A sweep file varying the human demonstrator's style: the job without human demos at its
    second style would train the first one's model, so it is recorded ``skipped``, naming the
    twin, before any data is collected."""
    from mtpi.core.records import read_record
    from mtpi.experiment import human_free_twin

    style = "style@collect.human.embodiment.style"
    (tmp_path / "styles.yaml").write_text(
        "defaults: [run, _self_]\nhydra:\n  sweeper:\n    params:\n"
        f"      {style}: matched,natural\n      data.human_demos: 0,5\n"
    )
    args = ["--config-dir", str(tmp_path), "--config-name", "styles", "-m", "experiment=smoke"]
    args += [f"{style}=natural", "data.human_demos=0", f"hydra.sweep.dir={tmp_path}/sweep"]
    proc = in_process("mtpi.run", tmp_path, *args, f"cache_dir={tmp_path}/cache")
    assert proc.returncode == 0, proc.stderr[-2000:]
    (record,) = [read_record(p) for p in (tmp_path / "sweep").rglob("results.json")]
    assert record["status"] == "skipped" and f"its twin at {style}=matched" in record["reason"]
    assert not (tmp_path / "cache").exists()  # nothing collected
    sweep = {style: ["matched", "natural"], "seed": ["0", "1"]}
    assert human_free_twin(0, [f"{style}=matched", "seed=1"], sweep) is None  # the cell trains
    assert human_free_twin(5, [f"{style}=natural"], sweep) is None  # with human demos: its own
    assert human_free_twin(0, ["seed=1"], sweep) is None  # the style left to its default
