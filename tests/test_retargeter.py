"""The keypoint retargeter: denoises what it was trained on, leaves clean human keypoints alone."""

import numpy as np
import torch

from mtpi.models.retargeter import (
    KeypointRetargeter,
    RetargetConfig,
    add_noise,
    spacing,
    train_retargeter,
)

# a hand-like template (pixels from the wrist): thumb base, thumb tip, index base, index tip
TEMPLATE = np.array([[0, 0], [10, -8], [18, -14], [22, 2], [34, 4]], dtype=np.float32)


def hand_keypoints(n: int, seed: int = 0) -> np.ndarray:
    """Random rotations, scales and positions of the template, with a little finger flexion."""
    rng = np.random.default_rng(seed)
    th = rng.uniform(-np.pi, np.pi, n)
    rot = np.stack([np.cos(th), -np.sin(th), np.sin(th), np.cos(th)], -1).reshape(n, 2, 2)
    flex = TEMPLATE[None] * np.concatenate(
        [np.ones((n, 3, 1)), rng.uniform(0.7, 1.0, (n, 2, 1))], 1
    )
    scale = rng.uniform(0.8, 1.2, (n, 1, 1))
    return (np.einsum("nij,nkj->nki", rot, flex) * scale + rng.uniform(20, 100, (n, 1, 2))).astype(
        np.float32
    )


def episodes_of(n: int, per_episode: int = 50) -> np.ndarray:
    return np.arange(n) // per_episode


def test_trained_retargeter_keeps_the_anchor_and_moves_with_the_hand():
    """Anchor-relative by design: the anchor passes unchanged and translating every keypoint
    translates the output by the same pixels (a trained model, not the zero-initialised one)."""
    model, _ = train_retargeter(
        hand_keypoints(500), episodes_of(500), RetargetConfig(noise_px=8.0, epochs=5)
    )
    kp = torch.from_numpy(hand_keypoints(16, seed=2))
    out = model(kp)
    assert torch.equal(out[:, 0], kp[:, 0])
    assert float((out - kp).abs().max()) > 0.05  # it learned something: not the identity
    shift = torch.tensor([13.0, -7.0])
    torch.testing.assert_close(model(kp + shift), out + shift, rtol=0, atol=1e-4)


def test_retargeter_reduces_the_noise_it_was_trained_on():
    cfg = RetargetConfig(noise_px=6.0, epochs=60)
    model, m = train_retargeter(hand_keypoints(2000), episodes_of(2000), cfg)
    # measured: noisy 4.6 px -> denoised 2.4 px, clean moved 1.0 px (8 noisy dims, ~4 dof hand)
    assert m["val_denoised_px"] < 0.6 * m["val_noisy_px"]
    assert m["val_clean_px"] < 0.5 * m["val_noisy_px"]  # close to identity on human keypoints
    assert not any(p.requires_grad for p in model.parameters())
    assert m["val_episodes"] == 4  # 10% of 40 episodes held out whole, not 10% of the frames


def test_noise_is_symmetric_and_spares_the_anchor():
    kp = torch.zeros(20000, 5, 2)
    noisy = add_noise(kp, 8.0, torch.Generator().manual_seed(0))
    assert torch.all(noisy[:, 0] == 0)
    assert abs(float(noisy[:, 1:].mean())) < 0.1 and float(noisy.abs().max()) <= 8.0
    assert 4.4 < float(noisy[:, 1:].std()) < 4.8  # U(-8, 8) has std 8 / sqrt(3) = 4.62


def test_robot_like_spacing_moves_towards_human_spacing():
    model, _ = train_retargeter(
        hand_keypoints(2000), episodes_of(2000), RetargetConfig(noise_px=8.0, epochs=60)
    )
    human = hand_keypoints(200, seed=1)
    robot = human.copy()
    robot[:, 1:] = robot[:, :1] + (robot[:, 1:] - robot[:, :1]) * 0.75  # a smaller "gripper"
    with torch.no_grad():
        moved = model(torch.from_numpy(robot)).numpy()
    gap_before = np.abs(spacing(robot) - spacing(human)).mean()
    gap_after = np.abs(spacing(moved) - spacing(human)).mean()
    assert gap_after < gap_before


def test_untrained_retargeter_is_the_identity():
    kp = torch.rand(6, 5, 2) * 100
    torch.testing.assert_close(KeypointRetargeter()(kp), kp)
