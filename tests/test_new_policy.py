"""What a new policy needs: one folder (its class and its declaration) and one yaml naming it.
The smallest learned track policy there is (``tests/mean_motion/``: each keypoint moves by a
learned offset per future step, the same for every scene) trains in the one trainer, reloads from
its checkpoint, is validated and runs closed-loop episodes in the one evaluator, with nothing
else changed."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from mtpi.config import EvalConfig, register, typed
from mtpi.core.checkpoint import read_checkpoint
from mtpi.core.paths import CONF
from mtpi.evaluation.evaluator import evaluate
from mtpi.policies import registry
from mtpi.policies.learned import load_policy
from mtpi.sim.config import TaskConfig
from mtpi.training import pipeline
from mtpi.training.validation import validate_tracks

FOLDER = Path(__file__).parent / "mean_motion"
STORE_EPISODES = (3, 4)  # robot, human lift episodes of the `stores` fixture (conftest)


def test_a_minimal_policy_trains_reloads_and_runs_closed_loop(stores, tmp_path):
    code = [
        line
        for f in sorted(FOLDER.glob("*.py"))
        for line in f.read_text().splitlines()
        if line.strip() and not line.lstrip().startswith(("#", '"""', "from ", "import "))
    ]
    assert len(code) <= 30, len(code)  # all the code a new policy needs, imports aside
    register()
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        cfg = compose(
            "train",
            overrides=[
                "retarget=off",
                f"data.robot_path={stores / 'robot'}",
                f"data.human_path={stores / 'human'}",
                "data.image_size=64",
                "data.val_demos=1",
                f"out={tmp_path / 'train'}",
                "trainer.steps=150",
                "trainer.lr=0.05",
                "trainer.batch_size=16",
                "trainer.warmup_steps=1",
                "trainer.progress=false",
            ],
        )
    yaml = OmegaConf.load(FOLDER / "mean_motion.yaml")  # policy=mean_motion in conf/policy/
    cfg.policy = OmegaConf.merge(yaml, {"image_size": 64})
    target = cfg.policy._target_
    result = pipeline.train(cfg)
    assert result["status"] == "ok" and result["steps"] == 150
    # a checkpoint builds only registered policies: a yaml in conf/policy/ registers one, and so
    # does register_policy for a class that lives outside mtpi
    with pytest.raises(Exception, match="not a registered policy"):
        load_policy(result["checkpoint"])
    registry.register_policy(target)
    try:
        assert registry.declared_spec(target).label == "mean motion"  # its folder's config.py
        policy = load_policy(result["checkpoint"])
        saved = read_checkpoint(result["checkpoint"])["state_dict"]["offset"]
        assert torch.equal(policy.offset, saved)
        # it learned the mean motion: closer than standing still on the demos it saw (lift's
        # scenes move different ways, so one motion for all of them is only a little closer;
        # untrained, the offset is 0 and the two errors are equal)
        train = pipeline.load_windows(typed(cfg), "robot", policy)[0]
        m = validate_tracks(policy, train, max_samples=128)
        assert m["track_px"] < 0.995 * m["no_motion_px"], m
        # the evaluator runs it like any other: renders what it observes, executes its tracks
        ev = EvalConfig(task=TaskConfig(name="lift"), num_episodes=1, max_steps=40)
        metrics = evaluate(ev, lambda: load_policy(result["checkpoint"]))
        assert metrics["episodes"][0]["length_steps"] == 40
        assert metrics["episodes"][0]["cycles"] >= 2
    finally:
        registry._registered["policy"].discard(target)


def test_a_plugin_module_registers_a_policy_from_the_command_line(tmp_path, monkeypatch):
    """``MTPI_PLUGINS=mod``: every entry point imports ``mod`` first; its register_* calls let
    a config (and a checkpoint) name a class outside conf/; a module that is not there is one
    line and exit 2."""
    import os
    import subprocess
    import sys

    from mtpi.core.errors import UserError

    target = "tests.mean_motion.MeanMotionPolicy"
    registry._registered["policy"].discard(target)
    (tmp_path / "my_plugin.py").write_text(
        f"from mtpi.policies.registry import register_policy\nregister_policy({target!r})\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    assert target not in registry.policy_targets()
    assert registry.load_plugins("my_plugin") == ["my_plugin"]
    assert target in registry.policy_targets()
    registry.check_policy_config({"_target_": target, "horizon": 4}, "a test config")
    with pytest.raises(UserError, match="cannot import no_such_plugin"):
        registry.load_plugins("my_plugin, no_such_plugin")
    proc = subprocess.run(
        [sys.executable, "-m", "mtpi.eval", "policy=oracle", "task=lift", "num_episodes=1"],
        env={**os.environ, "MTPI_PLUGINS": "no_such_plugin"},
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines()[-1].startswith("error: MTPI_PLUGINS=no_such_plugin")
