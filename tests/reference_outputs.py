"""Stored outputs of mtpi's networks and of each policy's loss on fixed inputs: a changed
initialisation, layer order or loss shows here in seconds, not through a slow train-to-fit test.

    python -m tests.reference_outputs --write    # after a deliberate change; commit the file

Each case seeds torch, builds its network (the policies from the composed training config of
their CPU preset, shrunk), runs it on inputs drawn from a seeded generator and returns named
tensors; ``tests/test_reference_outputs.py`` compares them with ``tests/reference/outputs.safetensors``.
"""

from __future__ import annotations

import argparse
import functools
from pathlib import Path

import numpy as np
import torch

from tests.factories import TINY_POLICIES as TESTED_SIZES

FILE = Path(__file__).resolve().parent / "reference" / "outputs.safetensors"
CONF = str(Path(__file__).resolve().parents[1] / "conf")
SEED = 0

# each learned policy's CPU preset, shrunk (the images of the batches below are 32 px); DP and ACT
# at the sizes their tests train (tests/factories.py)
POLICY_SIZES = {
    "mtpi": ["experiment=smoke", "policy.encoder.channels=[8,16]", "policy.encoder.out_dim=16",
             "policy.feature_dim=16", "policy.backbone.down_dims=[16,32]",
             "policy.backbone.diffusion_step_embed_dim=16"],
    "mtpi_kl_da": ["experiment=smoke", "loss=kl_da", "policy.encoder.channels=[8,16]",
                   "policy.encoder.out_dim=16", "policy.feature_dim=16",
                   "policy.backbone.down_dims=[16,32]", "policy.backbone.diffusion_step_embed_dim=16"],
    "dp": TESTED_SIZES["dp"],
    "act": TESTED_SIZES["act"],
}  # fmt: skip
BATCH, HORIZON, SIZE = 8, 16, 32


def _generator() -> torch.Generator:
    return torch.Generator().manual_seed(SEED)


def unet() -> dict[str, torch.Tensor]:
    from mtpi.models.backbones import ConditionalUnet1D

    torch.manual_seed(SEED)
    net = ConditionalUnet1D(
        input_dim=6, cond_dim=10, down_dims=(16, 32), diffusion_step_embed_dim=16
    )
    g = _generator()
    x, cond = torch.randn(BATCH, HORIZON, 6, generator=g), torch.randn(BATCH, 10, generator=g)
    return {"unet": net(x, torch.arange(BATCH) * 12, cond)}


def transformer() -> dict[str, torch.Tensor]:
    from mtpi.models.backbones import TransformerDenoiser

    torch.manual_seed(SEED)
    net = TransformerDenoiser(6, 10, horizon=HORIZON, d_model=32, n_heads=2, n_layers=2)
    net.eval()  # dropout off
    g = _generator()
    x, cond = torch.randn(BATCH, HORIZON, 6, generator=g), torch.randn(BATCH, 10, generator=g)
    return {"transformer": net(x, torch.arange(BATCH) * 12, cond)}


def encoders() -> dict[str, torch.Tensor]:
    from mtpi.models.encoders import resnet18, small_cnn

    images = torch.randint(0, 256, (2, 3, 64, 64), generator=_generator(), dtype=torch.uint8)
    out = {}
    for name, build in {
        "small_cnn": functools.partial(small_cnn, channels=(8, 16), out_dim=16),
        "resnet18": resnet18,
        "resnet18_spatial_softmax": functools.partial(resnet18, pool="spatial_softmax"),
    }.items():
        torch.manual_seed(SEED)
        net = build()
        net.eval()
        out[f"encoder.{name}"] = net(images)
    return out


def policy(name: str):
    """The policy ``name`` of the composed training config (``POLICY_SIZES``), seeded."""
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from mtpi.config import register
    from mtpi.training.pipeline import build_policy

    register()
    overrides = [*POLICY_SIZES[name], f"data.image_size={SIZE}", f"data.horizon={HORIZON}"]
    overrides += ["data.robot_path=unused", "out=unused"]
    overrides += ["data.human_path=unused"] if name.startswith("mtpi") else ["data.human_demos=0"]
    with initialize_config_dir(config_dir=CONF, version_base="1.3"):
        cfg = OmegaConf.to_object(compose("train", overrides=overrides))
    torch.manual_seed(SEED)
    return build_policy(cfg)[1]


def _track_batch(g: torch.Generator, k: int = 5) -> dict[str, torch.Tensor]:
    kp = torch.rand(BATCH, k, 2, generator=g) * (SIZE - 8) + 4
    future = kp[:, None] + torch.randn(BATCH, HORIZON, k, 2, generator=g).cumsum(1)
    return {
        "image": torch.randint(0, 256, (BATCH, 3, SIZE, SIZE), generator=g, dtype=torch.uint8),
        "keypoints": kp,
        "future": future,
        "future_mask": torch.rand(BATCH, HORIZON, k, generator=g) > 0.1,
        "grasp": (torch.rand(BATCH, HORIZON, generator=g) > 0.5).float(),
        "embodiment": torch.tensor([0, 1] * (BATCH // 2)),
    }


def _action_batch(g: torch.Generator, cameras: int, obs: int) -> dict[str, torch.Tensor]:
    return {
        "images": torch.randint(
            0, 256, (BATCH, obs, cameras, 3, SIZE, SIZE), generator=g, dtype=torch.uint8
        ),
        "proprio": torch.randn(BATCH, obs, 11, generator=g),
        "actions": torch.randn(BATCH, HORIZON, 7, generator=g) * 0.5,
        "action_pad": torch.arange(HORIZON).expand(BATCH, -1)
        >= HORIZON - torch.arange(BATCH)[:, None],
        "embodiment": torch.zeros(BATCH, dtype=torch.long),
    }


def policy_losses() -> dict[str, torch.Tensor]:
    """Each learned policy's loss terms on one fixed batch, after fitting its normaliser on
    fixed data, with torch's global generator (the diffusion noise and steps) seeded."""
    out = {}
    for name in POLICY_SIZES:
        p, g = policy(name), _generator()
        if p.spec.predicts == "tracks":
            batch = _track_batch(g)
            p.fit_normaliser(offsets=(batch["future"] - batch["keypoints"][:, None]).numpy())
        else:
            batch = _action_batch(g, len(p.cameras), p.spec.obs_horizon)
            p.fit_normaliser(
                actions=batch["actions"].flatten(0, 1).numpy(),
                proprio=batch["proprio"].flatten(0, 1).numpy(),
            )
        torch.manual_seed(SEED)
        losses = p.compute_loss(batch, progress=0.5)
        for term, value in losses.items():
            out[f"policy.{name}.{term}"] = torch.as_tensor(value).detach().reshape(-1)
    return out


CASES = (unet, transformer, encoders, policy_losses)


def compute() -> dict[str, torch.Tensor]:
    """Every case's named outputs (detached, float64 for storage)."""
    out = {}
    for case in CASES:
        out.update({k: v.detach().double().contiguous() for k, v in case().items()})
    return out


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--write", action="store_true", help=f"store the outputs in {FILE}")
    a = p.parse_args(argv)
    from safetensors.torch import save_file

    torch.set_num_threads(1)  # the stored values do not depend on the thread count
    out = compute()
    for k, v in out.items():
        print(f"{k}: {tuple(v.shape)} mean {v.mean():.6f}")
    if a.write:
        FILE.parent.mkdir(exist_ok=True)
        save_file(out, str(FILE), metadata={"torch": torch.__version__, "numpy": np.__version__})
        print(f"wrote {FILE}")


if __name__ == "__main__":
    main()
