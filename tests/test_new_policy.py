"""What a new policy needs: a class behind the interface and a config naming it. The smallest
learned track policy there is (each keypoint moves by a learned offset per future step, the
same for every scene) trains in the one trainer, reloads from its checkpoint, is validated and
runs closed-loop episodes in the one evaluator, with nothing else changed."""

from __future__ import annotations

import inspect

import numpy as np
import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from torch import nn

from mtpi.config import EvalConfig, register, typed
from mtpi.core.checkpoint import read_checkpoint
from mtpi.core.paths import CONF
from mtpi.data.images import keypoint_scale
from mtpi.evaluation.evaluator import evaluate
from mtpi.policies import registry
from mtpi.policies.base import Observation, PolicySpec, Prediction
from mtpi.policies.learned import LearnedPolicy, load_policy
from mtpi.sim.config import TaskConfig
from mtpi.training import pipeline
from mtpi.training.validation import validate_tracks

STORE_EPISODES = (3, 4)  # robot, human lift episodes of the `stores` fixture (conftest)


class MeanMotionPolicy(LearnedPolicy):
    """Future keypoints (B, H, K, 2) = current ones + a learned offset per step and keypoint."""

    spec = PolicySpec(label="mean motion", observes=("views", "keypoints"), predicts="tracks")

    def __init__(self, horizon: int = 16, num_keypoints: int = 5, image_size: int = 64):
        super().__init__()
        self.image_size = image_size
        self.offset = nn.Parameter(torch.zeros(horizon, num_keypoints, 2))  # image_size pixels
        self.register_buffer("scale", torch.ones(()))

    def fit_normaliser(self, offsets: np.ndarray) -> None:
        self.scale.fill_(float(np.nanstd(offsets)))

    def compute_loss(self, batch, progress: float = 0.0) -> dict:
        moved = batch["keypoints"][:, None] + self.offset * self.scale - batch["future"]
        error = (moved.norm(dim=-1) * batch["future_mask"]).sum() / batch["future_mask"].sum()
        return {"total": error}

    def predict(self, obs: Observation) -> Prediction:
        s = keypoint_scale(*obs.images.shape[1:3], self.image_size)  # images: (V, H, W, 3)
        step = (self.offset * self.scale).detach().numpy() / s
        tracks = obs.keypoints[:, None] + step  # (V, H, K, 2) pixels of the observed images
        return Prediction(tracks=tracks, grasp=np.zeros(tracks.shape[:2]))


TARGET = f"{__name__}.MeanMotionPolicy"


def test_a_minimal_policy_trains_reloads_and_runs_closed_loop(stores, tmp_path):
    lines = len(inspect.getsource(MeanMotionPolicy).splitlines())
    assert lines <= 30, lines  # the class above is all the code a new policy needs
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
    cfg.policy = OmegaConf.create({"_target_": TARGET, "image_size": 64})  # policy=<its yaml>
    result = pipeline.train(cfg)
    assert result["status"] == "ok" and result["steps"] == 150
    # a checkpoint builds only registered policies: a yaml in conf/policy/ registers one, and so
    # does register_policy for a class that lives outside mtpi
    with pytest.raises(Exception, match="not a registered policy"):
        load_policy(result["checkpoint"])
    registry.register_policy(TARGET)
    try:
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
        registry._registered["policy"].discard(TARGET)
