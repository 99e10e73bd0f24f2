"""Denoising backbones for the track diffusion policy.

Both backbones share one interface::

    out = model(sample, timestep, cond)
    # sample   (B, T, D)  noisy action / track sequence (T = horizon, D = per-step dim)
    # timestep (B,) int or float tensor, or a scalar tensor / Python number broadcast to B
    # cond     (B, C)     global condition (e.g. encoded observations)
    # out      (B, T, D)  the denoising target: the noise (``prediction_type: epsilon``, the
    #                     paper's) or the clean sample (``sample``, the CPU presets'), as the
    #                     scheduler says (``models/diffusion.py``)

``ConditionalUnet1D``: a 1D temporal U-Net with FiLM conditioning, following the architecture of
Diffusion Policy (Chi et al. 2023), re-implemented here.
``TransformerDenoiser``: a small time-series diffusion transformer whose input tokens attend to
two condition tokens (diffusion step, global condition) through cross-attention.
"""

from __future__ import annotations

import math

import torch
from torch import nn

__all__ = [
    "SinusoidalPosEmb",
    "Conv1dBlock",
    "ConditionalResidualBlock1D",
    "Downsample1d",
    "Upsample1d",
    "ConditionalUnet1D",
    "TransformerDenoiser",
]


def _broadcast_timestep(timestep: torch.Tensor | int | float, batch: int, device) -> torch.Tensor:
    """Return ``timestep`` as a (B,) tensor on ``device`` (scalars are broadcast to B)."""
    t = torch.as_tensor(timestep, device=device)
    if t.ndim == 0:
        t = t.expand(batch)
    if t.shape != (batch,):
        raise ValueError(f"timestep must be a scalar or shape ({batch},), got {tuple(t.shape)}")
    return t


class SinusoidalPosEmb(nn.Module):
    """Sinusoidal embedding of a (B,) step tensor -> (B, dim) (half sin, half cos)."""

    def __init__(self, dim: int):
        super().__init__()
        if dim % 2 != 0:
            raise ValueError(f"SinusoidalPosEmb dim must be even, got {dim}")
        self.dim = dim

    def forward(self, t: torch.Tensor) -> torch.Tensor:
        half = self.dim // 2
        scale = math.log(10000.0) / max(half - 1, 1)
        freqs = torch.exp(torch.arange(half, device=t.device, dtype=torch.float32) * -scale)
        args = t.float()[:, None] * freqs[None, :]
        return torch.cat([args.sin(), args.cos()], dim=-1)


def _step_encoder(embed_dim: int, out_dim: int) -> nn.Sequential:
    """(B,) step -> sinusoidal (B, embed_dim) -> MLP (Mish) -> (B, out_dim)."""
    return nn.Sequential(
        SinusoidalPosEmb(embed_dim),
        nn.Linear(embed_dim, embed_dim * 4),
        nn.Mish(),
        nn.Linear(embed_dim * 4, out_dim),
    )


class Conv1dBlock(nn.Module):
    """Conv1d -> GroupNorm -> Mish. (B, C_in, T) -> (B, C_out, T) (same padding)."""

    def __init__(self, in_channels: int, out_channels: int, kernel_size: int, n_groups: int = 8):
        super().__init__()
        self.block = nn.Sequential(
            nn.Conv1d(in_channels, out_channels, kernel_size, padding=kernel_size // 2),
            nn.GroupNorm(n_groups, out_channels),
            nn.Mish(),
        )

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.block(x)


class ConditionalResidualBlock1D(nn.Module):
    """Two Conv1dBlocks with FiLM conditioning between them, plus a residual connection.

    x (B, C_in, T), cond (B, cond_dim) -> (B, C_out, T). The condition is mapped by Mish+Linear
    to a per-channel scale and bias applied after the first conv block:
    ``h = scale * h + bias``. The residual uses a 1x1 conv when C_in != C_out.
    """

    def __init__(
        self,
        in_channels: int,
        out_channels: int,
        cond_dim: int,
        kernel_size: int = 5,
        n_groups: int = 8,
    ):
        super().__init__()
        self.out_channels = out_channels
        self.block1 = Conv1dBlock(in_channels, out_channels, kernel_size, n_groups)
        self.block2 = Conv1dBlock(out_channels, out_channels, kernel_size, n_groups)
        self.cond_encoder = nn.Sequential(nn.Mish(), nn.Linear(cond_dim, 2 * out_channels))
        self.residual_conv = (
            nn.Conv1d(in_channels, out_channels, 1)
            if in_channels != out_channels
            else nn.Identity()
        )

    def forward(self, x: torch.Tensor, cond: torch.Tensor) -> torch.Tensor:
        h = self.block1(x)
        film = self.cond_encoder(cond).unsqueeze(-1)  # (B, 2*C_out, 1)
        scale, bias = film.chunk(2, dim=1)
        h = scale * h + bias
        h = self.block2(h)
        return h + self.residual_conv(x)


class Downsample1d(nn.Module):
    """Strided conv, halves the length: (B, C, T) -> (B, C, T/2)."""

    def __init__(self, dim: int):
        super().__init__()
        self.conv = nn.Conv1d(dim, dim, 3, stride=2, padding=1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.conv(x)


class Upsample1d(nn.Module):
    """Transposed conv, doubles the length: (B, C, T) -> (B, C, 2T)."""

    def __init__(self, dim: int):
        super().__init__()
        self.conv = nn.ConvTranspose1d(dim, dim, 4, stride=2, padding=1)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.conv(x)


class ConditionalUnet1D(nn.Module):
    """1D temporal U-Net denoiser with FiLM global conditioning (Diffusion Policy style).

    Args:
        input_dim: D, per-step dimension of the sample.
        cond_dim: C, dimension of the global condition.
        down_dims: channel widths of the U-Net levels; each level except the last halves T,
            so the horizon T must be divisible by ``2 ** (len(down_dims) - 1)``.
        kernel_size: temporal conv kernel size (odd).
        n_groups: GroupNorm groups (must divide every entry of ``down_dims``).
        diffusion_step_embed_dim: width of the sinusoidal step embedding and its MLP output.

    forward(sample (B, T, D), timestep (B,) or scalar, cond (B, C)) -> (B, T, D).
    """

    def __init__(
        self,
        input_dim: int,
        cond_dim: int,
        down_dims: tuple[int, ...] | list[int] = (256, 512, 1024),
        kernel_size: int = 5,
        n_groups: int = 8,
        diffusion_step_embed_dim: int = 256,
    ):
        super().__init__()
        down_dims = tuple(int(d) for d in down_dims)
        if len(down_dims) < 1:
            raise ValueError("down_dims must have at least one entry")
        if kernel_size % 2 != 1:
            raise ValueError(f"kernel_size must be odd, got {kernel_size}")
        for d in down_dims:
            if d % n_groups != 0:
                raise ValueError(f"n_groups={n_groups} must divide every down_dim, got {d}")
        self.input_dim = input_dim
        self.cond_dim = cond_dim
        self.down_dims = down_dims
        # T must survive len(down_dims)-1 halvings exactly, so skips line up with upsampled maps.
        self.horizon_multiple = 2 ** (len(down_dims) - 1)

        dsed = diffusion_step_embed_dim
        self.diffusion_step_encoder = _step_encoder(dsed, dsed)
        global_cond_dim = dsed + cond_dim

        def res(cin: int, cout: int) -> ConditionalResidualBlock1D:
            return ConditionalResidualBlock1D(cin, cout, global_cond_dim, kernel_size, n_groups)

        all_dims = (input_dim, *down_dims)
        in_out = list(zip(all_dims[:-1], all_dims[1:], strict=True))
        n_levels = len(in_out)

        self.down_modules = nn.ModuleList()
        for i, (cin, cout) in enumerate(in_out):
            is_last = i == n_levels - 1
            self.down_modules.append(
                nn.ModuleList(
                    [
                        res(cin, cout),
                        res(cout, cout),
                        Downsample1d(cout) if not is_last else nn.Identity(),
                    ]
                )
            )

        mid = down_dims[-1]
        self.mid_modules = nn.ModuleList([res(mid, mid), res(mid, mid)])

        # Up path: one level per downsampling, input = current features ++ skip features.
        self.up_modules = nn.ModuleList()
        for cin, cout in reversed(in_out[1:]):
            self.up_modules.append(
                nn.ModuleList([res(cout * 2, cin), res(cin, cin), Upsample1d(cin)])
            )

        self.final_conv = nn.Sequential(
            Conv1dBlock(down_dims[0], down_dims[0], kernel_size, n_groups),
            nn.Conv1d(down_dims[0], input_dim, 1),
        )

    def forward(
        self,
        sample: torch.Tensor,
        timestep: torch.Tensor | int | float,
        cond: torch.Tensor,
    ) -> torch.Tensor:
        """sample (B, T, D), timestep (B,) or scalar, cond (B, C) -> denoising target (B, T, D)."""
        if sample.ndim != 3 or sample.shape[-1] != self.input_dim:
            raise ValueError(f"sample must be (B, T, {self.input_dim}), got {tuple(sample.shape)}")
        B, T, _ = sample.shape
        if T % self.horizon_multiple != 0:
            raise ValueError(
                f"horizon T={T} must be divisible by {self.horizon_multiple} "
                f"for down_dims={self.down_dims}"
            )
        if cond.shape != (B, self.cond_dim):
            raise ValueError(f"cond must be ({B}, {self.cond_dim}), got {tuple(cond.shape)}")
        t = _broadcast_timestep(timestep, B, sample.device)

        global_cond = torch.cat([self.diffusion_step_encoder(t), cond], dim=-1)  # (B, dsed + C)
        x = sample.transpose(1, 2)  # (B, D, T)

        skips = []
        for res1, res2, down in self.down_modules:
            x = res2(res1(x, global_cond), global_cond)
            skips.append(x)
            x = down(x)
        for block in self.mid_modules:
            x = block(x, global_cond)
        for res1, res2, up in self.up_modules:
            x = torch.cat([x, skips.pop()], dim=1)
            x = res2(res1(x, global_cond), global_cond)
            x = up(x)

        x = self.final_conv(x)  # (B, D, T)
        return x.transpose(1, 2)


class TransformerDenoiser(nn.Module):
    """Time-series diffusion transformer denoiser (simplified TransformerForDiffusion).

    Input tokens: ``Linear(input_dim -> d_model)`` of each of the T steps plus a learned
    positional embedding (max length ``horizon``). Memory: two condition tokens,
    [diffusion-step embedding (sinusoidal + MLP), ``Linear(cond_dim -> d_model)``], attended
    through cross-attention by an ``nn.TransformerDecoder`` (batch_first, pre-norm). Output:
    final LayerNorm + ``Linear(d_model -> input_dim)``.

    forward(sample (B, T, D), timestep (B,) or scalar, cond (B, C)) -> (B, T, D), T <= horizon.
    """

    def __init__(
        self,
        input_dim: int,
        cond_dim: int,
        horizon: int,
        d_model: int = 256,
        n_layers: int = 4,
        n_heads: int = 4,
        dropout: float = 0.0,
    ):
        super().__init__()
        if d_model % n_heads != 0:
            raise ValueError(f"n_heads={n_heads} must divide d_model={d_model}")
        if d_model % 2 != 0:
            raise ValueError(f"d_model must be even, got {d_model}")
        self.input_dim = input_dim
        self.cond_dim = cond_dim
        self.horizon = horizon

        self.input_emb = nn.Linear(input_dim, d_model)
        self.pos_emb = nn.Parameter(torch.zeros(1, horizon, d_model))
        nn.init.normal_(self.pos_emb, std=0.02)
        self.step_encoder = _step_encoder(d_model, d_model)
        self.cond_emb = nn.Linear(cond_dim, d_model)
        self.drop = nn.Dropout(dropout)

        layer = nn.TransformerDecoderLayer(
            d_model=d_model,
            nhead=n_heads,
            dim_feedforward=4 * d_model,
            dropout=dropout,
            activation="gelu",
            batch_first=True,
            norm_first=True,
        )
        self.decoder = nn.TransformerDecoder(layer, num_layers=n_layers)
        self.ln_f = nn.LayerNorm(d_model)
        self.head = nn.Linear(d_model, input_dim)

    def forward(
        self,
        sample: torch.Tensor,
        timestep: torch.Tensor | int | float,
        cond: torch.Tensor,
    ) -> torch.Tensor:
        """sample (B, T, D), timestep (B,) or scalar, cond (B, C) -> denoising target (B, T, D)."""
        if sample.ndim != 3 or sample.shape[-1] != self.input_dim:
            raise ValueError(f"sample must be (B, T, {self.input_dim}), got {tuple(sample.shape)}")
        B, T, _ = sample.shape
        if T > self.horizon:
            raise ValueError(f"sequence length T={T} exceeds horizon={self.horizon}")
        if cond.shape != (B, self.cond_dim):
            raise ValueError(f"cond must be ({B}, {self.cond_dim}), got {tuple(cond.shape)}")
        t = _broadcast_timestep(timestep, B, sample.device)

        tokens = self.drop(self.input_emb(sample) + self.pos_emb[:, :T])  # (B, T, d_model)
        memory = torch.stack([self.step_encoder(t), self.cond_emb(cond)], dim=1)  # (B, 2, d)
        memory = self.drop(memory)
        h = self.decoder(tokens, memory)  # (B, T, d_model)
        return self.head(self.ln_f(h))
