"""Tests for the noise-prediction backbones (small sizes, CPU, seeded)."""

from __future__ import annotations

import pytest
import torch

from mtpi.models.backbones import ConditionalUnet1D, TransformerDenoiser

D, C, T, B = 4, 6, 16, 3


def _unet(**kw) -> ConditionalUnet1D:
    kw.setdefault("down_dims", (32, 64))
    return ConditionalUnet1D(D, C, kernel_size=3, n_groups=8, diffusion_step_embed_dim=32, **kw)


def _transformer() -> TransformerDenoiser:
    return TransformerDenoiser(D, C, horizon=T, d_model=32, n_layers=2, n_heads=4)


BACKBONES = {"unet": _unet, "transformer": _transformer}


@pytest.fixture(params=list(BACKBONES))
def model(request) -> torch.nn.Module:
    torch.manual_seed(0)
    return BACKBONES[request.param]()


def _batch(b: int = B, seed: int = 1):
    g = torch.Generator().manual_seed(seed)
    sample = torch.randn(b, T, D, generator=g)
    t = torch.randint(0, 100, (b,), generator=g)
    cond = torch.randn(b, C, generator=g)
    return sample, t, cond


def test_output_shape(model):
    sample, t, cond = _batch()
    out = model(sample, t, cond)
    assert out.shape == sample.shape == (B, T, D)
    assert torch.isfinite(out).all()


def test_scalar_and_float_timestep(model):
    sample, _, cond = _batch()
    model.eval()
    with torch.no_grad():
        a = model(sample, torch.tensor(7), cond)
        b = model(sample, torch.full((B,), 7, dtype=torch.long), cond)
        c = model(sample, torch.full((B,), 7.0), cond)
    torch.testing.assert_close(a, b)
    torch.testing.assert_close(a, c)


def test_condition_and_timestep_matter(model):
    sample, t, cond = _batch()
    model.eval()
    with torch.no_grad():
        base = model(sample, t, cond)
        other_cond = model(sample, t, cond + torch.randn_like(cond))
        other_t = model(sample, t + 37, cond)
    assert (base - other_cond).abs().max() > 1e-4
    assert (base - other_t).abs().max() > 1e-4


def test_unet_rejects_indivisible_horizon():
    torch.manual_seed(0)
    net = _unet(down_dims=(32, 64, 128))
    with pytest.raises(ValueError, match=r"horizon T=15 must be divisible by 4"):
        net(torch.randn(2, 15, D), torch.tensor([1, 2]), torch.randn(2, C))
    assert net(torch.randn(2, 16, D), torch.tensor([1, 2]), torch.randn(2, C)).shape == (2, 16, D)


def test_transformer_rejects_too_long_sequence():
    net = _transformer()
    with pytest.raises(ValueError, match="exceeds horizon"):
        net(torch.randn(2, T + 1, D), torch.tensor(0), torch.randn(2, C))


def test_gradients_reach_every_parameter(model):
    sample, t, cond = _batch()
    model(sample, t, cond).pow(2).mean().backward()
    missing = [n for n, p in model.named_parameters() if p.grad is None]
    assert not missing, f"parameters without gradient: {missing}"


def test_tiny_overfit(model):
    torch.manual_seed(0)
    sample, t, cond = _batch(b=8, seed=2)
    target = torch.randn(8, T, D, generator=torch.Generator().manual_seed(3))
    opt = torch.optim.Adam(model.parameters(), lr=1e-3)
    with torch.no_grad():
        first = torch.nn.functional.mse_loss(model(sample, t, cond), target).item()
    for _ in range(150):
        opt.zero_grad()
        loss = torch.nn.functional.mse_loss(model(sample, t, cond), target)
        loss.backward()
        opt.step()
    with torch.no_grad():
        last = torch.nn.functional.mse_loss(model(sample, t, cond), target).item()
    assert last < first / 10, f"MSE {first:.4f} -> {last:.4f}"
