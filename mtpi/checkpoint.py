"""Look into a checkpoint, or convert one of mtpi 0.1 (a torch pickle) to the current format.

    python -m mtpi.checkpoint show RUN/checkpoints/last.safetensors
    python -m mtpi.checkpoint upgrade RUN/checkpoints/last.pt [--out NEW.safetensors]

``show`` prints the task, policy, step and last validation without reading the weights.
``upgrade`` writes ``last.safetensors`` beside ``last.pt`` (kept as it is), after which
``mtpi.eval checkpoint=...`` and ``mtpi.train ... resume=true`` open the run again. It reads the
pickle with torch's restricted unpickler (``weights_only=True``), allowing only the numpy types
that mtpi 0.1 wrote (its RNG state), and refuses a file that names any other Python object, so
converting runs no code from the file either. Even so, convert only files you trust: a converted
checkpoint is as trustworthy as the run that trained it. Format: ``docs/checkpoints.md``.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path

import numpy as np

from mtpi.core.checkpoint import (
    CHECKPOINT_KEYS,
    FILE_NAME,
    LEGACY_FILE_NAME,
    is_torch_pickle,
    read_checkpoint_info,
    save_checkpoint,
)
from mtpi.core.errors import UserError

# The globals beyond torch's own in a checkpoint of mtpi 0.1: np.random.get_state()'s array and
# numpy scalars in metrics (numpy 1.x spells the module numpy.core, numpy 2.x numpy._core), and
# the classes of the numeric dtypes those arrays unpickle with (numpy.dtypes.UInt32DType, ...).
LEGACY_GLOBALS = {
    "numpy.dtype",
    "numpy.ndarray",
    "numpy.core.multiarray._reconstruct",
    "numpy.core.multiarray.scalar",
    "numpy._core.multiarray._reconstruct",
    "numpy._core.multiarray.scalar",
}
NUMERIC_DTYPES = sorted(
    {type(np.dtype(c)) for c in "?" + np.typecodes["AllInteger"] + np.typecodes["AllFloat"]},
    key=str,
)


def _resolve(name: str):
    module, attr = name.rsplit(".", 1)
    try:
        return getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError):
        return None


def upgraded_path(old: Path) -> Path:
    """``checkpoints/last.pt`` -> ``checkpoints/last.safetensors``; ``x.pt`` -> ``x.safetensors``."""
    return (
        old.with_name(FILE_NAME)
        if old.name == LEGACY_FILE_NAME
        else old.with_suffix(".safetensors")
    )


def read_legacy(path: Path) -> dict:
    """The payload of an mtpi 0.1 checkpoint, read without running code from it."""
    import torch

    if not path.is_file():
        raise UserError(f"no checkpoint at {path}")
    if not is_torch_pickle(path):
        raise UserError(f"{path} is not a torch pickle; `python -m mtpi.checkpoint show {path}`")
    try:
        named = set(torch.serialization.get_unsafe_globals_in_checkpoint(str(path)))
    except Exception as e:  # not a zip archive torch can list: not written by mtpi 0.1's torch.save
        raise UserError(f"cannot read {path} as an mtpi 0.1 checkpoint ({type(e).__name__})") from e
    foreign = sorted(named - LEGACY_GLOBALS)
    if foreign:
        raise UserError(
            f"{path} names Python objects an mtpi checkpoint never holds ({', '.join(foreign)}); "
            "not converted, and nothing in it was run"
        )
    allowed = [obj for obj in map(_resolve, sorted(named)) if obj is not None]
    allowed += NUMERIC_DTYPES  # an array's dtype unpickles as its class (numpy.dtypes.UInt32DType)
    try:
        with torch.serialization.safe_globals(allowed):
            ckpt = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as e:
        reason = str(e).splitlines()[0] if str(e) else type(e).__name__
        raise UserError(f"cannot read {path} as an mtpi 0.1 checkpoint: {reason}") from e
    missing = [k for k in CHECKPOINT_KEYS if not isinstance(ckpt, dict) or k not in ckpt]
    if missing:
        raise UserError(f"{path} is not an mtpi checkpoint (missing {', '.join(missing)})")
    return ckpt


def upgrade(old: str | Path, out: str | Path | None = None) -> Path:
    """Convert ``old`` (mtpi 0.1) into ``out`` (default: ``upgraded_path(old)``); ``old`` is kept."""
    from mtpi.policies.registry import check_policy_config

    old = Path(old)
    new = Path(out) if out is not None else upgraded_path(old)
    if new.exists():
        raise UserError(f"{new} exists already; remove it or give --out")
    ckpt = read_legacy(old)
    check_policy_config(ckpt["policy_config"], f"checkpoint {old}")
    save_checkpoint(new, ckpt)
    return new


def describe(path: str | Path) -> str:
    """What ``show`` prints: a few lines on the run the checkpoint comes from."""
    ckpt = read_checkpoint_info(path)
    state = ckpt.get("train_state", {})
    metrics = {k: round(v, 4) for k, v in ckpt.get("metrics", {}).items() if isinstance(v, float)}
    lines = [
        f"{path}",
        f"  task: {ckpt['task']}",
        f"  policy: {ckpt['policy_config'].get('_target_')}",
        f"  step: {state.get('step')} (finished: {ckpt.get('finished')})",
        f"  last validation: {json.dumps(metrics)}",
    ]
    return "\n".join(lines)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(
        prog="python -m mtpi.checkpoint",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = p.add_subparsers(dest="command", required=True)
    show = sub.add_parser("show", help="print what a checkpoint holds (not its weights)")
    show.add_argument("path")
    up = sub.add_parser("upgrade", help="convert an mtpi 0.1 checkpoint (last.pt)")
    up.add_argument("old", help="the mtpi 0.1 checkpoint (RUN/checkpoints/last.pt)")
    up.add_argument("--out", help="where the converted file goes (default: beside OLD)")
    a = p.parse_args(argv)
    try:
        if a.command == "show":
            print(describe(a.path))
        else:
            new = upgrade(a.old, a.out)
            print(f"converted {a.old} -> {new} ({a.old} kept as it was)")
    except UserError as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
