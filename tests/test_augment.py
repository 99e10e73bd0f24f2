"""Training-time augmentation (``mtpi.data.augment``) against what each transform must do to an
image whose pixels are known: brightness scales a sample, contrast turns it about its mean, a
shift moves the image and its keypoints alike, and one seed gives one draw."""

from __future__ import annotations

import torch

from mtpi.data.augment import augment
from mtpi.data.config import AugmentConfig

B, S = 6, 16


def images(seed: int = 0) -> torch.Tensor:
    """(B, 3, S, S) uint8 in 60..190: no transform below clips them."""
    g = torch.Generator().manual_seed(seed)
    return torch.randint(60, 190, (B, 3, S, S), generator=g, dtype=torch.uint8)


def only(**kw) -> AugmentConfig:
    return AugmentConfig(**{"brightness": 0.0, "contrast": 0.0, "noise_std": 0.0, **kw})


def seeded(seed: int) -> torch.Generator:
    return torch.Generator().manual_seed(seed)


def test_disabled_is_the_image_in_zero_one_and_nothing_else_changes():
    img = images()
    batch = {"image": img, "keypoints": torch.ones(B, 5, 2)}
    out = augment(batch, AugmentConfig(enabled=False))
    torch.testing.assert_close(out["image"], img.float() / 255)
    assert out["keypoints"] is batch["keypoints"] and batch["image"] is img  # input untouched


def test_brightness_scales_each_sample_by_one_factor_within_its_range():
    x = images().float() / 255
    out = augment({"image": images()}, only(brightness=0.2), seeded(1))["image"]
    ratio = out / x  # (B, 3, S, S): one factor per sample
    per_sample = ratio.flatten(1)
    torch.testing.assert_close(per_sample.min(1).values, per_sample.max(1).values)
    factors = per_sample[:, 0]
    assert ((factors >= 0.8) & (factors <= 1.2)).all() and len(set(factors.tolist())) == B


def test_contrast_turns_each_sample_about_its_mean():
    """out = (x - m) c + m, with m the sample's mean over every 4th pixel and one c per sample."""
    x = images().float() / 255
    out = augment({"image": images()}, only(contrast=0.3), seeded(2))["image"]
    m = x[:, :, ::4, ::4].mean(dim=(1, 2, 3), keepdim=True)
    for i in range(B):
        far = (x[i] - m[i]).abs() > 0.05  # pixels whose slope is well defined
        c = (out[i] - m[i])[far] / (x[i] - m[i])[far]
        torch.testing.assert_close(c, c[0].expand_as(c), rtol=1e-4, atol=1e-4)
        assert 0.7 <= float(c[0]) <= 1.3


def test_noise_has_the_configured_scale_and_zero_mean():
    x = images().float() / 255
    out = augment({"image": images()}, only(noise_std=0.02), seeded(3))["image"]
    d = out - x
    assert abs(float(d.std()) - 0.02) < 0.002 and abs(float(d.mean())) < 0.002


def test_a_shift_moves_the_image_and_its_keypoints_by_the_same_pixels():
    """One bright pixel at the keypoint, a dark image: after the shift the bright pixel sits at
    the moved keypoint; the future moves alike, so the offsets (the targets) are unchanged."""
    img = torch.full((B, 3, S, S), 20, dtype=torch.uint8)
    kp = torch.tensor([[8.0, 7.0]]).repeat(B, 5, 1)  # (B, K, 2) u right, v down
    img[:, :, 7, 8] = 250
    future = kp[:, None] + torch.arange(4.0).view(1, 4, 1, 1)  # (B, H, K, 2)
    batch = {"image": img, "keypoints": kp, "future": future}
    out = augment(batch, only(shift_px=3), seeded(4))
    moved = out["keypoints"][:, 0]  # (B, 2)
    assert not torch.equal(moved, kp[:, 0]) and ((moved - kp[:, 0]).abs() <= 3).all()
    for i in range(B):
        u, v = moved[i].long().tolist()
        assert out["image"][i, 0].argmax() == v * S + u, i
    torch.testing.assert_close(out["future"] - out["keypoints"][:, None], future - kp[:, None])


def test_one_seed_one_draw_and_every_image_of_an_action_batch_drawn_apart():
    cfg = AugmentConfig(shift_px=2)
    a = augment({"image": images()}, cfg, seeded(5))["image"]
    torch.testing.assert_close(augment({"image": images()}, cfg, seeded(5))["image"], a)
    assert not torch.equal(augment({"image": images()}, cfg, seeded(6))["image"], a)
    # action batches: (B, T, N, 3, S, S); a brightness factor per image, not per sample
    stack = images().view(2, 3, 1, 3, S, S)
    out = augment({"images": stack}, only(brightness=0.2), seeded(7))["images"]
    assert out.shape == (2, 3, 1, 3, S, S)
    factors = (out / (stack.float() / 255)).flatten(3)[..., 0].flatten()
    assert len(set(factors.tolist())) == 6
