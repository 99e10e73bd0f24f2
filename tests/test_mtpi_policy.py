"""The MT-π policy: losses and their weights, masking, a reloaded state predicts identically."""

import functools

import numpy as np
import torch

from mtpi.models.backbones import ConditionalUnet1D
from mtpi.models.encoders import small_cnn
from mtpi.policies.base import Observation
from mtpi.policies.mtpi import MTPiPolicy


def tiny_policy(**kw) -> MTPiPolicy:
    torch.manual_seed(0)
    return MTPiPolicy(
        encoder=small_cnn(channels=(8, 16), out_dim=16),
        backbone=functools.partial(
            ConditionalUnet1D, down_dims=(32, 64), diffusion_step_embed_dim=32
        ),
        horizon=8,
        image_size=32,
        feature_dim=32,
        num_train_timesteps=50,
        num_inference_steps=8,
        **kw,
    )


def batch(n: int = 4, seed: int = 0) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(seed)
    kp = torch.rand(n, 5, 2, generator=g) * 20 + 6
    motion = torch.linspace(0.5, 4.0, 8)[None, :, None, None] * torch.tensor([1.0, -0.5])
    future = kp[:, None] + motion * torch.arange(1, n + 1).view(n, 1, 1, 1) / n
    return {
        "image": torch.randint(0, 256, (n, 3, 32, 32), generator=g, dtype=torch.uint8),
        "keypoints": kp,
        "future": future,
        "future_mask": torch.ones(n, 8, 5, dtype=torch.bool),
        "grasp": (torch.arange(8) >= 4).float().expand(n, 8),
        "embodiment": torch.tensor([0, 1] * (n // 2)),
    }


def test_losses_and_weights_applied_once():
    b = batch()
    p = tiny_policy(kl_weight=0.5, da_weight=0.25)
    p.fit_normaliser((b["future"] - b["keypoints"][:, None]).numpy())
    torch.manual_seed(1)
    out = p.compute_loss(b, progress=0.3)
    assert set(out) == {
        "diffusion",
        "kl",
        "kl_chance",
        "da",
        "da_lambda",
        "da_acc",
        "feature_std",
        "total",
    }
    expected = out["diffusion"] + 0.5 * out["kl"] + 0.25 * out["da"]
    torch.testing.assert_close(out["total"], expected)
    assert p.da.last_lambda > 0
    # masked points do not count: corrupting a masked future point leaves the loss unchanged
    b2 = {k: v.clone() for k, v in b.items()}
    b2["future_mask"][0, 3, 2] = False
    torch.manual_seed(1)
    ref = p.compute_loss(b2, 0.3)["diffusion"]
    b2["future"][0, 3, 2] += 1e4
    torch.manual_seed(1)
    torch.testing.assert_close(p.compute_loss(b2, 0.3)["diffusion"], ref)


def test_kl_warmup_ramps_the_weight_once():
    b = batch(8)
    p = tiny_policy(kl_weight=2.0, kl_warmup=0.5)
    torch.manual_seed(1)
    out = p.compute_loss(b, progress=0.1)
    terms = p.loss_terms(out, progress=0.1)
    torch.testing.assert_close(terms["kl"], 2.0 * 0.2 * out["kl"])
    torch.testing.assert_close(p.loss_terms(out, progress=0.9)["kl"], 2.0 * out["kl"])
    torch.testing.assert_close(out["total"], terms["diffusion"] + terms["kl"])


def test_reloaded_state_predicts_identically(tmp_path):
    b = batch()
    p = tiny_policy()
    p.fit_normaliser((b["future"] - b["keypoints"][:, None]).numpy())
    torch.save(p.state_dict(), tmp_path / "p.pt")
    q = tiny_policy()
    q.load_state_dict(torch.load(tmp_path / "p.pt"))
    obs = Observation(
        images=b["image"][:2].permute(0, 2, 3, 1).numpy(),
        keypoints=b["keypoints"][:2].numpy(),
        cameras=[],
        step=0,
    )
    p.eval(), q.eval()
    torch.manual_seed(3)
    a = p.predict(obs)
    torch.manual_seed(3)
    c = q.predict(obs)
    np.testing.assert_array_equal(a.tracks, c.tracks)
    assert a.tracks.shape == (2, 8, 5, 2) and a.grasp.shape == (2, 8)


def test_sampling_noise_is_seeded_per_episode():
    from mtpi.policies.base import EpisodeContext

    b = batch()
    p = tiny_policy().eval()
    p.fit_normaliser((b["future"] - b["keypoints"][:, None]).numpy())
    obs = Observation(
        images=b["image"][:2].permute(0, 2, 3, 1).numpy(),
        keypoints=b["keypoints"][:2].numpy(),
        cameras=[],
        step=0,
    )
    runs = {}
    for key, seed in (("a", 7), ("b", 7), ("c", 8)):
        torch.manual_seed(hash(key) % 1000)  # the global RNG does not matter
        p.reset(EpisodeContext("lift", seed))
        runs[key] = [p.predict(obs).tracks for _ in range(2)]
    np.testing.assert_array_equal(runs["a"][0], runs["b"][0])
    np.testing.assert_array_equal(runs["a"][1], runs["b"][1])
    assert not np.array_equal(runs["a"][0], runs["a"][1])  # fresh noise at each call
    assert not np.array_equal(runs["a"][0], runs["c"][0])
