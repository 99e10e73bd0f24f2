"""The trainer on real simulated lift episodes: learning, checkpoints, resume, run-dir safety."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf

from mtpi.config import register
from mtpi.core.checkpoint import checkpoint_path, kept_checkpoints, read_checkpoint
from mtpi.core.errors import UserError
from mtpi.core.schema import DEFAULT_HAND_SUBSET
from mtpi.data.store import EpisodeStore
from mtpi.data.windows import WindowDataset
from mtpi.policies.learned import load_policy
from mtpi.training import pipeline
from mtpi.training.diagnostics import term_grad_norms
from mtpi.training.loggers import read_metrics
from mtpi.training.trainer import Trainer
from mtpi.training.validation import validate_tracks
from tests.factories import smoke_train_config as config

CONF = str(Path(__file__).resolve().parents[1] / "conf")
register()


STORE_EPISODES = (3, 4)  # robot, human lift episodes of the `stores` fixture (conftest)


def digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.mark.slow  # ~20-30 s; the fast suite must stay under 15 min on 2 cores
def test_tiny_model_overfits_a_few_episodes(stores, tmp_path):
    cfg = config(
        stores,
        tmp_path,
        "trainer.steps=400",
        "data.val_demos=0",
        "retarget=off",
        "trainer.lr=2e-3",
        "data.image_size=64",
        "data.augment.enabled=false",
    )
    result = pipeline.train(cfg)
    assert result["status"] == "ok" and result["steps"] == 400
    policy = load_policy(result["checkpoint"])
    for emb in ("robot", "human"):
        m = validate_tracks(policy, WindowDataset(stores / emb, horizon=16, image_size=64), 128)
        # the training windows are fitted far better than predicting no motion
        assert m["track_px"] < 0.5 * m["no_motion_px"], (emb, m)
    rows = read_metrics(tmp_path / "metrics.jsonl")
    losses = [r["train/diffusion"] for r in rows if "train/diffusion" in r]
    assert np.mean(losses[-3:]) < 0.3 * losses[0]


def test_checkpoint_holds_ema_weights_and_reloads_identically(stores, tmp_path):
    result = pipeline.train(config(stores, tmp_path, "trainer.steps=30", "trainer.keep_every=12"))
    ckpt = read_checkpoint(result["checkpoint"])
    online, ema = ckpt["train_state"]["model"], ckpt["state_dict"]
    assert any(not torch.equal(online[k], ema[k]) for k in ema)  # EMA, not the online weights
    policy = load_policy(result["checkpoint"])
    val = WindowDataset(stores / "robot", ckpt["config"]["data"] and [0], horizon=16, image_size=32)
    a, b = (
        validate_tracks(policy, val, 32),
        validate_tracks(load_policy(result["checkpoint"]), val, 32),
    )
    assert a == b
    # the validation stored at the end of training was computed with exactly these weights
    robot_val = WindowDataset(
        stores / "robot", result["data"]["robot"]["val_episodes"], horizon=16, image_size=32
    )
    again = validate_tracks(policy, robot_val, ckpt["config"]["data"]["val_samples"], seed=0)
    assert again["track_px"] == pytest.approx(ckpt["metrics"]["val/robot/track_px"], abs=1e-5)
    assert torch.equal(policy.offset_norm.scale, ema["offset_half_range"])  # the stored name
    assert policy.retargeter is not None and "retargeter.mlp.0.weight" in ema
    # the views it was trained with: the robot store's calibration, which evaluation checks
    first = result["data"]["robot"]["train_episodes"][0]
    assert ckpt["cameras"] == EpisodeStore.open(stores / "robot").read_attrs(first).cameras
    assert ckpt["fps"] == 10.0  # record.frame_skip 2 at 20 Hz: what evaluation's control checks
    # trainer.keep_every: the checkpoint of every 12th step kept beside last, as it was then
    kept = kept_checkpoints(tmp_path)
    assert list(kept) == [12, 24] and not list(tmp_path.glob("checkpoints/*.tmp"))
    early = [read_checkpoint(p) for p in kept.values()]
    assert [(c["train_state"]["step"], c["finished"]) for c in early] == [(12, False), (24, False)]
    for c in early:
        assert any(not torch.equal(c["state_dict"][k], v) for k, v in ema.items())
    assert load_policy(kept[12]).retargeter is not None  # evaluation loads it as it loads last


@pytest.mark.parametrize("prefetch", [0, 2])  # inline, and batches from the background thread
def test_resume_continues_where_the_run_stopped(stores, tmp_path, monkeypatch, prefetch):
    steps = ["trainer.steps=24", "trainer.ckpt_every=10", "trainer.log_every=2", "loss=da"]
    steps.append(f"trainer.prefetch={prefetch}")
    straight = pipeline.train(config(stores, tmp_path / "a", *steps))

    original = Trainer.save

    def crash_after_first_save(self, finished=False):
        original(self, finished)
        if self.step == 10:
            raise RuntimeError("simulated crash")

    monkeypatch.setattr(Trainer, "save", crash_after_first_save)
    with pytest.raises(RuntimeError, match="simulated crash"):
        pipeline.train(config(stores, tmp_path / "b", *steps))
    monkeypatch.setattr(Trainer, "save", original)
    assert json.loads((tmp_path / "b" / "results.json").read_text())["status"] == "failed"
    with pytest.raises(UserError, match="resume=true"):  # an unfinished run is not replaced
        pipeline.train(config(stores, tmp_path / "b", *steps))
    resumed = pipeline.train(config(stores, tmp_path / "b", *steps, "resume=true"))
    a, b = read_checkpoint(straight["checkpoint"]), read_checkpoint(resumed["checkpoint"])
    assert b["train_state"]["step"] == 24 and b["finished"]
    for k, v in a["train_state"]["model"].items():
        assert torch.equal(v, b["train_state"]["model"][k]), k
    for k, v in a["state_dict"].items():
        assert torch.equal(v, b["state_dict"][k]), k
    # the log continues: every step logged once, the DA schedule moving up from 0
    rows = [r for r in read_metrics(tmp_path / "b" / "metrics.jsonl") if "train/da" in r]
    assert [r["step"] for r in rows] == list(range(2, 25, 2))
    lam = [r["train/da_lambda"] for r in rows]
    assert lam[0] > 0 and all(x < y for x, y in zip(lam, lam[1:], strict=False))
    assert resumed["retargeter"] == straight["retargeter"]


def test_finished_run_is_not_overwritten_unless_asked(stores, tmp_path):
    pipeline.train(config(stores, tmp_path, "trainer.steps=4"))
    ckpt = checkpoint_path(tmp_path)
    before = digest(ckpt)
    with pytest.raises(UserError, match="finished run"):
        pipeline.train(config(stores, tmp_path, "trainer.steps=4"))
    assert digest(ckpt) == before
    # resume=true on a finished run is a no-op (sweeps can be relaunched safely)
    assert (
        pipeline.train(config(stores, tmp_path, "trainer.steps=4", "resume=true"))["status"] == "ok"
    )
    assert digest(ckpt) == before
    result = pipeline.train(config(stores, tmp_path, "trainer.steps=6", "overwrite=true"))
    assert result["steps"] == 6 and digest(ckpt) != before


def test_resume_refuses_a_different_config(stores, tmp_path, monkeypatch):
    def stop(self, finished=False):
        raise KeyboardInterrupt

    monkeypatch.setattr(Trainer, "run_validation", stop)
    with pytest.raises(KeyboardInterrupt):
        pipeline.train(config(stores, tmp_path, "trainer.steps=4", "trainer.ckpt_every=2"))
    assert json.loads((tmp_path / "results.json").read_text())["status"] == "interrupted"
    with pytest.raises(UserError, match="differs .* in: policy, data"):
        pipeline.train(
            config(stores, tmp_path, "trainer.steps=4", "data.image_size=48", "resume=true")
        )


def test_retargeter_report_and_data_selection(stores, tmp_path):
    result = pipeline.train(
        config(stores, tmp_path, "trainer.steps=2", "data.human_demos=2", "data.robot_demos=1")
    )
    r = result["retargeter"]
    assert r["val_denoised_px"] < r["val_noisy_px"]
    human, robot = result["data"]["human"], result["data"]["robot"]
    assert human["val_episodes"] == robot["val_episodes"] == [0, 1]  # data.val_demos=2
    assert len(human["train_episodes"]) == 2 and len(robot["train_episodes"]) == 1
    assert human["hand_subset"] == list(DEFAULT_HAND_SUBSET)  # the wrist anchor, recorded
    assert human["style"] == "natural"  # the demonstrator's execution, from the store's episodes
    with pytest.raises(UserError, match="robot_demos=9 with data.val_demos=2 needs 11"):
        pipeline.train(config(stores, tmp_path / "x", "data.robot_demos=9"))
    with pytest.raises(UserError, match="retarget=on needs human demos"):
        pipeline.train(config(stores, tmp_path / "y", "data.human_path=null"))


def test_wandb_logger_runs_offline(stores, tmp_path, monkeypatch):
    """``logger=wandb`` as a sweep job runs it (docs/sweeps.md): offline, nothing sent; the run's
    transaction log (what ``wandb sync`` uploads later) holds the sweep's group, the job's name
    and tags, its config and its metrics."""
    monkeypatch.setenv("WANDB_MODE", "offline")
    monkeypatch.setenv("WANDB_SILENT", "true")
    job = ["logger.group=heatmap_test", "logger.run_name='data.robot_demos=5,seed=0'"]
    result = pipeline.train(
        config(stores, tmp_path, "trainer.steps=2", "logger=wandb", *job, "logger.tags=[t1]")
    )
    assert result["status"] == "ok"
    runs = list((tmp_path / "wandb").glob("offline-run-*/run-*.wandb"))
    assert len(runs) == 1, "wandb wrote no offline run"
    log = runs[0].read_bytes()
    for expected in (b"heatmap_test", b"data.robot_demos=5,seed=0", b"t1", b"trainer", b"train/"):
        assert expected in log, expected
    assert (tmp_path / "metrics.jsonl").exists()  # the local log is always written


def test_predict_feeds_the_encoder_what_training_fed_it(stores):
    """Closed loop gives ``predict`` the camera's 64 px frames; training saw the dataset's 32 px
    uint8 windows of the same frames. Both paths must give the policy the same tensor (the old
    ``predict`` resized with torch into 0-255 floats, 255x the training inputs)."""
    from functools import partial

    from mtpi.data.store import EpisodeStore
    from mtpi.models.backbones import ConditionalUnet1D
    from mtpi.models.encoders import small_cnn
    from mtpi.policies.base import Observation
    from mtpi.policies.mtpi import MTPiPolicy

    torch.manual_seed(0)
    policy = MTPiPolicy(
        encoder=small_cnn(channels=(8, 16), out_dim=16),
        backbone=partial(ConditionalUnet1D, down_dims=(32, 64), diffusion_step_embed_dim=32),
        horizon=16,
        image_size=32,
        feature_dim=32,
        num_inference_steps=4,
    ).eval()
    ds = WindowDataset(stores / "robot", [0], horizon=16, image_size=32)
    store = EpisodeStore.open(stores / "robot")
    views = store.read_attrs(0).views
    t = 5
    frames = np.stack([store.read_array(0, f"views/{v}/rgb")[t] for v in views])
    kp = np.stack([store.read_array(0, f"views/{v}/keypoints")[t] for v in views])
    assert frames.shape[1:3] == (64, 64)
    obs = Observation(images=frames, keypoints=kp.astype(np.float32), cameras=[], step=0)
    policy._generator = torch.Generator().manual_seed(11)
    got = policy.predict(obs)
    # the dataset's windows of the same frame, one per view (sequence v of episode 0)
    rows = [int(np.flatnonzero((ds.index[:, 0] == s) & (ds.index[:, 1] == t))[0]) for s in (0, 1)]
    b = ds.__getitems__(rows)
    assert b["image"].dtype == torch.uint8
    tracks, grasp = policy.sample(b["image"], b["keypoints"], torch.Generator().manual_seed(11))
    np.testing.assert_allclose(got.tracks * 0.5, tracks.numpy(), rtol=0, atol=1e-4)
    np.testing.assert_allclose(got.grasp, grasp.numpy(), rtol=0, atol=1e-5)
    with pytest.raises(ValueError, match=r"\[0, 1\]"):  # 0-255 floats are refused, not scaled
        policy.sample(b["image"].float(), b["keypoints"])


def test_alignment_gradients_stay_comparable_to_the_task_on_a_real_batch(stores, tmp_path):
    """On a batch of simulated lift windows at initialisation (the feature std of a fresh
    encoder is ~0.003), neither alignment term's gradient on the encoder dwarfs the diffusion
    term's. The former KL started at 70-1260x (quickstart, measured) and starved the task; the
    DA ratio is the weight times the DANN lambda, ~1 here."""
    c = OmegaConf.to_object(config(stores, tmp_path, "loss=kl_da", "retarget=off"))
    trainer = pipeline.setup(c, None).trainer
    _, _, batch = next(trainer._batches())
    ratios = []
    for seed in range(3):
        torch.manual_seed(seed)
        losses = trainer.policy.compute_loss(batch, progress=1.0)
        g = term_grad_norms(trainer.policy, losses, 1.0)
        ratios.append((g["grad/kl_over_diffusion"], g["grad/da_over_diffusion"]))
    assert all(kl < 20 and da < 20 for kl, da in ratios), ratios
    assert all(kl > 0 for kl, _ in ratios)  # the KL does act (the domains differ at init)
