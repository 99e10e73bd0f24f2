"""ACT: Action Chunking with Transformers (Zhao et al. 2023) on end-effector deltas.

As in its reference implementation (tonyzhaozh/act, LeRobot's ``policies/act``): each camera's
image becomes a feature map (ResNet-18 at paper size) projected to ``d_model`` tokens with 2D
sinusoidal positions; with a proprioception token and a latent token they form the input of a
transformer encoder; a decoder of ``chunk_size`` learned queries cross-attends to it and a
linear head predicts the action chunk. Training is a conditional VAE: a transformer encoder over
``[CLS, proprio, actions]`` gives the latent's mean and log-variance, the loss is L1 on the
(unpadded) actions plus ``kl_weight`` x KL; at test time the latent is 0. Execution: the first
``n_action_steps`` of each chunk, or, with ``temporal_ensemble_coeff`` set, a query every frame
and the exponentially weighted average (weights ``exp(-coeff * i)``, ``i = 0`` the oldest) of
every chunk's prediction for that frame; the rest of the newest chunk is returned too, as the
controller's look-ahead. Actions and proprioception are mean / std normalised.
"""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional

from mtpi.core.schema import ACTION_DIM, PROPRIO_DIM
from mtpi.policies.act.config import SPEC, ACTConfig
from mtpi.policies.action_policy import ActionPolicy
from mtpi.policies.base import Prediction


def sinusoid_2d(h: int, w: int, dim: int) -> torch.Tensor:
    """(h * w, dim) sine / cosine positions of a feature map (half the channels per axis)."""
    quarter = dim // 4
    freq = 1.0 / (10000 ** (torch.arange(quarter) / quarter))
    ys, xs = torch.meshgrid(torch.arange(h), torch.arange(w), indexing="ij")
    parts = []
    for coord in (ys.flatten(), xs.flatten()):
        ang = coord[:, None].float() * freq[None]
        parts += [ang.sin(), ang.cos()]
    pe = torch.cat(parts, dim=-1)
    return functional.pad(pe, (0, dim - pe.shape[-1]))


class ACTPolicy(ActionPolicy):
    """Args:
    encoder: zero-argument factory of an image encoder with ``feature_map`` / ``map_channels``
        (a ``_partial_`` config), called once per camera.
    cameras: stored views the policy sees; chunk_size: predicted actions (100 in the paper at
    50 Hz; 16 frames here = 1.6 s); n_action_steps: executed per prediction.
    d_model, n_heads, dim_feedforward, n_encoder_layers, n_decoder_layers, n_vae_layers, dropout:
    the transformers; attention_dropout: on the attention weights (None: ``dropout``, as
    ``nn.Transformer`` does; on a CPU it keeps attention off the fused kernel, which has none);
    latent_dim, kl_weight: the CVAE (32, 10 in the paper).
    temporal_ensemble_coeff: None (execute chunks) or the ensembling weight (0.01 in the paper).
    """

    spec = SPEC

    def __init__(
        self,
        encoder,
        cameras: tuple[str, ...] = ACTConfig.cameras,
        chunk_size: int = ACTConfig.chunk_size,
        n_action_steps: int = ACTConfig.n_action_steps,
        image_size: int = ACTConfig.image_size,
        d_model: int = ACTConfig.d_model,
        n_heads: int = ACTConfig.n_heads,
        dim_feedforward: int = ACTConfig.dim_feedforward,
        n_encoder_layers: int = ACTConfig.n_encoder_layers,
        n_decoder_layers: int = ACTConfig.n_decoder_layers,
        n_vae_layers: int = ACTConfig.n_vae_layers,
        latent_dim: int = ACTConfig.latent_dim,
        kl_weight: float = ACTConfig.kl_weight,
        dropout: float = ACTConfig.dropout,
        attention_dropout: float | None = ACTConfig.attention_dropout,
        temporal_ensemble_coeff: float | None = ACTConfig.temporal_ensemble_coeff,
    ):
        if temporal_ensemble_coeff is not None:
            n_action_steps = 1  # query every frame
        super().__init__(
            encoder,
            cameras,
            obs_horizon=1,
            n_action_steps=n_action_steps,
            chunk=chunk_size,
            chunk_name="chunk_size",
            image_size=image_size,
            norm="meanstd",
        )
        if d_model % n_heads or d_model % 4:
            raise ValueError(f"d_model={d_model} must be divisible by n_heads={n_heads} and by 4")
        self.chunk_size, self.latent_dim, self.kl_weight = chunk_size, latent_dim, kl_weight
        self.ensemble_coeff = temporal_ensemble_coeff
        self.input_proj = nn.ModuleList(
            nn.Conv2d(e.map_channels, d_model, 1) for e in self.encoders
        )
        layer = dict(
            d_model=d_model,
            nhead=n_heads,
            dim_feedforward=dim_feedforward,
            dropout=dropout,
            batch_first=True,
        )
        self.encoder = nn.TransformerEncoder(nn.TransformerEncoderLayer(**layer), n_encoder_layers)
        self.decoder = nn.TransformerDecoder(nn.TransformerDecoderLayer(**layer), n_decoder_layers)
        self.vae_encoder = nn.TransformerEncoder(nn.TransformerEncoderLayer(**layer), n_vae_layers)
        if attention_dropout is not None:
            for m in self.modules():
                if isinstance(m, nn.MultiheadAttention):
                    m.dropout = attention_dropout
        self.vae_cls = nn.Parameter(torch.zeros(1, 1, d_model))
        self.vae_proprio = nn.Linear(PROPRIO_DIM, d_model)
        self.vae_action = nn.Linear(ACTION_DIM, d_model)
        self.vae_pos = nn.Parameter(torch.randn(1, chunk_size + 2, d_model) * 0.02)
        self.latent_head = nn.Linear(d_model, 2 * latent_dim)
        self.latent_in = nn.Linear(latent_dim, d_model)
        self.proprio_in = nn.Linear(PROPRIO_DIM, d_model)
        self.token_pos = nn.Parameter(torch.randn(1, 2, d_model) * 0.02)  # latent, proprio
        self.queries = nn.Parameter(torch.randn(1, chunk_size, d_model) * 0.02)
        self.action_head = nn.Linear(d_model, ACTION_DIM)
        self._ensemble: list[tuple[int, torch.Tensor]] = []
        self._frame = 0

    def _image_tokens(self, images: torch.Tensor) -> torch.Tensor:
        """(B, N, 3, S, S) -> (B, N * h * w, d_model) tokens with 2D positions."""
        tokens = []
        for i, (enc, proj) in enumerate(zip(self.encoders, self.input_proj, strict=True)):
            fmap = proj(enc.feature_map(images[:, i]))  # (B, d, h, w)
            pos = sinusoid_2d(*fmap.shape[-2:], fmap.shape[1]).to(fmap)
            tokens.append(fmap.flatten(2).transpose(1, 2) + pos)
        return torch.cat(tokens, dim=1)

    def _decode(self, images, proprio_n, latent) -> torch.Tensor:
        """Normalised action chunk (B, chunk, 7) from (B, N, 3, S, S), (B, 11), (B, latent)."""
        first = torch.stack([self.latent_in(latent), self.proprio_in(proprio_n)], dim=1)
        memory = self.encoder(torch.cat([first + self.token_pos, self._image_tokens(images)], 1))
        out = self.decoder(self.queries.expand(len(images), -1, -1), memory)
        return self.action_head(out)

    def compute_loss(self, batch: dict[str, torch.Tensor], progress: float = 0.0) -> dict:
        images, proprio = batch["images"][:, -1], batch["proprio"][:, -1].float()
        proprio_n = self.proprio_norm(proprio)
        actions = self.action_norm(batch["actions"][:, : self.chunk_size].float())
        pad = batch["action_pad"][:, : self.chunk_size]
        seq = torch.cat(
            [
                self.vae_cls.expand(len(actions), -1, -1),
                self.vae_proprio(proprio_n)[:, None],
                self.vae_action(actions),
            ],
            dim=1,
        )
        key_pad = torch.cat([torch.zeros_like(pad[:, :2]), pad], dim=1)
        stats = self.latent_head(
            self.vae_encoder(seq + self.vae_pos, src_key_padding_mask=key_pad)[:, 0]
        )
        mu, logvar = stats.chunk(2, dim=-1)
        latent = mu + (0.5 * logvar).exp() * torch.randn_like(mu)
        pred = self._decode(images, proprio_n, latent)
        keep = (~pad).float()[..., None]
        l1 = (functional.l1_loss(pred, actions, reduction="none") * keep).sum() / (
            keep.sum() * ACTION_DIM
        ).clamp(min=1.0)
        kl = (-0.5 * (1 + logvar - mu.pow(2) - logvar.exp())).sum(-1).mean()
        return {"l1": l1, "kl": kl, "total": l1 + self.kl_weight * kl}

    @torch.no_grad()
    def sample_actions(self, images, proprio, generator=None) -> torch.Tensor:
        """(B, 1, N, 3, S, S), (B, 1, 11) -> (B, chunk, 7) actions (latent 0, as at test time)."""
        proprio_n = self.proprio_norm(proprio[:, -1].float())
        latent = torch.zeros(len(images), self.latent_dim, device=proprio_n.device)
        return self.action_norm.inverse(self._decode(images[:, -1], proprio_n, latent))

    def reset(self, context) -> None:
        super().reset(context)
        self._ensemble, self._frame = [], 0

    def execute(self, chunk: torch.Tensor) -> Prediction:
        """A predicted chunk (chunk, 7) -> its first ``n_action_steps``, or with ensembling the
        weighted average of every chunk's action for this frame, then this chunk's look-ahead."""
        if self.ensemble_coeff is None:
            return super().execute(chunk)
        self._ensemble = [(s, c) for s, c in self._ensemble if s + len(c) > self._frame]
        self._ensemble.append((self._frame, chunk))
        now = torch.stack([c[self._frame - s] for s, c in self._ensemble])  # oldest first
        w = torch.exp(-self.ensemble_coeff * torch.arange(len(now), dtype=now.dtype))
        self._frame += 1
        chunk = chunk.clone()
        chunk[0] = (w[:, None] * now).sum(0) / w.sum()  # executed; the newest chunk looks ahead
        return Prediction(actions=chunk.cpu().numpy(), execute=1)
