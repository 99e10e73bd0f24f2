"""Independent seed streams, so robot and human scenes are not paired and evaluation scenes never
repeat a training scene."""

from __future__ import annotations

import numpy as np

STREAMS = {"robot": 1, "human": 2, "eval": 3, "perturb": 4}  # perturb: test-time scene changes


def episode_seed(seed: int, stream: str, index: int, attempt: int = 0) -> int:
    """A 32-bit seed for episode ``index`` (try ``attempt``) of ``stream``, derived from ``seed``."""
    ss = np.random.SeedSequence(entropy=seed, spawn_key=(STREAMS[stream], index, attempt))
    return int(ss.generate_state(1)[0])
