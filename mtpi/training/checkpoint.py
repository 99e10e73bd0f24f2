"""Training checkpoints: written atomically, readable by ``mtpi.policies.base.load_policy``.

Keys: ``policy_config`` (``_target_`` config of the policy), ``state_dict`` (the **EMA** weights,
with the normaliser and retargeter), ``task``, ``config`` (the whole run config), ``finished``,
``metrics`` (last validation), and ``train_state`` (online weights, optimizer, LR schedule, EMA,
step, data position and RNG states) from which ``resume=true`` continues.
"""

from __future__ import annotations

import os
import random
from pathlib import Path

import numpy as np
import torch


def checkpoint_path(run_dir: str | Path) -> Path:
    """Where a training run in ``run_dir`` keeps its checkpoint."""
    return Path(run_dir) / "checkpoints" / "last.pt"


def save_checkpoint(path: str | Path, payload: dict) -> None:
    """Write ``payload`` to ``path`` via a temporary file and a rename (never half-written)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    torch.save(payload, tmp)
    os.replace(tmp, path)


def load_checkpoint(path: str | Path) -> dict:
    return torch.load(Path(path), map_location="cpu", weights_only=False)


def rng_state() -> dict:
    state = {
        "torch": torch.get_rng_state(),
        "numpy": np.random.get_state(),  # noqa: NPY002 (global state of third-party code)
        "python": random.getstate(),
    }
    if torch.cuda.is_available():
        state["cuda"] = torch.cuda.get_rng_state_all()
    return state


def set_rng_state(state: dict) -> None:
    torch.set_rng_state(state["torch"])
    np.random.set_state(state["numpy"])  # noqa: NPY002
    random.setstate(state["python"])
    if "cuda" in state and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(state["cuda"])
