"""Inputs of a policy's configured shapes with random content, built without data: a training
batch (the keys and shapes its windows give) and one control cycle's inference inputs. For checks
that a config builds and computes a loss, and for counting a policy's FLOPs (``mtpi.bench.cluster``);
a loss on them measures nothing.

    batch = example_batch(policy, n=2, image_size=128, horizon=16)   # policy.compute_loss(batch)
    infer = example_inference(policy, image_size=128)                # infer(): one cycle's call
"""

from __future__ import annotations

from collections.abc import Callable

import torch

from mtpi.core.schema import EMBODIMENT_ID, KEYPOINT_NAMES, PROPRIO_DIM, TRACK_VIEWS


def _images(shape: tuple[int, ...], g: torch.Generator) -> torch.Tensor:
    return torch.randint(0, 256, shape, generator=g, dtype=torch.uint8)


def example_batch(
    policy, n: int, image_size: int, horizon: int, seed: int = 0
) -> dict[str, torch.Tensor]:
    """A training batch of ``n`` windows: track windows (``image`` (n, 3, S, S) uint8,
    ``keypoints`` (n, K, 2) px, ``future`` (n, H, K, 2) px, ``future_mask``, ``grasp`` (n, H),
    ``embodiment`` alternating robot / human) or, for an action policy, action windows
    (``images`` (n, T, N, 3, S, S), ``proprio`` (n, T, 11), ``actions`` (n, H, 7) ...)."""
    g = torch.Generator().manual_seed(seed)
    S, H, K = image_size, horizon, len(KEYPOINT_NAMES)
    ids = torch.tensor([EMBODIMENT_ID["robot"], EMBODIMENT_ID["human"]])
    if policy.spec.predicts == "actions":
        T, N = policy.spec.obs_horizon, len(policy.cameras)
        return {
            "images": _images((n, T, N, 3, S, S), g),
            "proprio": torch.randn(n, T, PROPRIO_DIM, generator=g),
            "actions": torch.randn(n, H, 7, generator=g) * 0.01,
            "action_pad": torch.zeros(n, H, dtype=torch.bool),
            "embodiment": torch.full((n,), EMBODIMENT_ID["robot"]),
        }
    kp = torch.rand(n, K, 2, generator=g) * S
    return {
        "image": _images((n, 3, S, S), g),
        "keypoints": kp,
        "future": kp[:, None] + torch.randn(n, H, K, 2, generator=g),
        "future_mask": torch.ones(n, H, K, dtype=torch.bool),
        "grasp": torch.zeros(n, H),
        "embodiment": ids[torch.arange(n) % 2],
    }


def example_inference(policy, image_size: int, seed: int = 0) -> Callable[[], torch.Tensor]:
    """One control cycle's prediction, as the evaluator asks it: a track policy samples the
    tracks of each tracked view (a batch of ``len(TRACK_VIEWS)``), an action policy one chunk
    from its stacked observations (a batch of 1)."""
    g = torch.Generator().manual_seed(seed)
    S, K = image_size, len(KEYPOINT_NAMES)
    if policy.spec.predicts == "actions":
        T, N = policy.spec.obs_horizon, len(policy.cameras)
        images, proprio = (
            _images((1, T, N, 3, S, S), g),
            torch.randn(1, T, PROPRIO_DIM, generator=g),
        )
        return lambda: policy.sample_actions(images, proprio, torch.Generator().manual_seed(seed))
    V = len(TRACK_VIEWS)
    images, kp = _images((V, 3, S, S), g), torch.rand(V, K, 2, generator=g) * S
    return lambda: policy.sample(images, kp, torch.Generator().manual_seed(seed))[0]
