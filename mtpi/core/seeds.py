"""Independent seed streams, so robot and human scenes are not paired and evaluation scenes never
repeat a training scene. Test scenes come in three splits, each its own stream: ``dev`` (what
presets, control and thresholds are chosen on and everything exploratory runs), ``test`` (what
the tables before the protocols reported) and ``final`` (only runs of a committed protocol,
``docs/results/protocols/``: ``mtpi.evaluation.protocol`` refuses any other)."""

from __future__ import annotations

import numpy as np

# "eval" / "perturb": the dev split's scenes and their test-time changes (the one stream before
# the split existed, so dev scenes are the scenes of every earlier record); "test" / "perturb_test"
STREAMS = {
    "robot": 1,
    "human": 2,
    "eval": 3,
    "perturb": 4,
    "test": 5,
    "perturb_test": 6,
    "final": 7,
    "perturb_final": 8,
}
SPLITS = {  # scene, change streams
    "dev": ("eval", "perturb"),
    "test": ("test", "perturb_test"),
    "final": ("final", "perturb_final"),
}
PROTOCOL_SPLITS = ("final",)  # evaluated only under a committed protocol (evaluation/protocol.py)


def episode_seed(seed: int, stream: str, index: int, attempt: int = 0) -> int:
    """A 32-bit seed for episode ``index`` (try ``attempt``) of ``stream``, derived from ``seed``."""
    ss = np.random.SeedSequence(entropy=seed, spawn_key=(STREAMS[stream], index, attempt))
    return int(ss.generate_state(1)[0])


def scene_seed(seed: int, split: str, index: int) -> int:
    """The seed of test scene ``index`` of ``split`` (``dev``, ``test`` or ``final``)."""
    return episode_seed(seed, _split(split)[0], index)


def perturb_seed(seed: int, split: str, index: int) -> int:
    """The seed of the test-time change (``conf/perturb``) of scene ``index`` of ``split``."""
    return episode_seed(seed, _split(split)[1], index)


def _split(split: str) -> tuple[str, str]:
    if split not in SPLITS:
        raise ValueError(f"split must be one of {', '.join(SPLITS)}, got {split!r}")
    return SPLITS[split]


def check_seed(seed: int) -> None:
    """Seeds feed numpy's SeedSequence (core/seeds.py), which takes non-negative integers."""
    if seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got seed={seed}")
