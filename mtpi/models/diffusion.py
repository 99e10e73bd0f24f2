"""Denoising diffusion over action sequences, shared by MT-π (track offsets + grasp) and
Diffusion Policy (end-effector deltas + gripper): diffusers' DDPM schedule for training, DDIM for
sampling, a conditional backbone ``backbone(x (B, H, D), t (B,), cond (B, C)) -> (B, H, D)``
(``models/backbones.py``)."""

from __future__ import annotations

import torch
from diffusers import DDIMScheduler, DDPMScheduler


def make_schedulers(num_train_timesteps: int, prediction_type: str):
    """(training DDPM, sampling DDIM) schedulers: squared-cosine betas, samples clipped to
    [-1, 1] (actions are normalised to that range); ``prediction_type`` epsilon or sample."""
    sched = dict(
        num_train_timesteps=num_train_timesteps,
        beta_schedule="squaredcos_cap_v2",
        prediction_type=prediction_type,
        clip_sample=True,
    )
    return DDPMScheduler(**sched), DDIMScheduler(**sched)


def diffusion_loss(
    backbone, scheduler: DDPMScheduler, x0: torch.Tensor, cond: torch.Tensor, weight=None
) -> torch.Tensor:
    """Mean squared error of the denoiser at a random timestep per sample, weighted per element
    by ``weight`` (B, H, D) (masked entries 0; None = all count)."""
    noise = torch.randn_like(x0)
    t = torch.randint(0, scheduler.config.num_train_timesteps, (len(x0),), device=x0.device)
    pred = backbone(scheduler.add_noise(x0, noise, t), t, cond)
    target = noise if scheduler.config.prediction_type == "epsilon" else x0
    if weight is None:
        return ((pred - target) ** 2).mean()
    return ((pred - target) ** 2 * weight).sum() / weight.sum().clamp(min=1.0)


@torch.no_grad()
def diffusion_sample(
    backbone,
    scheduler: DDIMScheduler,
    shape: tuple[int, ...],
    cond: torch.Tensor,
    num_inference_steps: int,
    generator: torch.Generator | None = None,
) -> torch.Tensor:
    """A (B, H, D) sample from noise drawn with ``generator``, in ``num_inference_steps``."""
    x = torch.randn(shape, generator=generator, device=cond.device)
    scheduler.set_timesteps(num_inference_steps)
    for t in scheduler.timesteps:
        out = backbone(x, t.expand(len(x)).to(cond.device), cond)
        x = scheduler.step(out, t, x, generator=generator).prev_sample
    return x
