"""Shared plumbing for the Hydra entry points: rendering backend, one-line errors."""

from __future__ import annotations

import functools
import os
import sys


def setup_rendering() -> None:
    """Pick a headless OpenGL backend before mujoco is imported (EGL, else OSMesa)."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    if os.environ["MUJOCO_GL"] == "osmesa":
        os.environ.setdefault("PYOPENGL_PLATFORM", "osmesa")


class UserError(Exception):
    """Bad input from the user: printed as one line, exit code 2."""


def one_line_errors(fn):
    """Turn known user errors into ``error: ...`` on stderr and exit code 2."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        from mtpi.data.store import StoreError

        try:
            return fn(*args, **kwargs)
        except (UserError, StoreError) as e:
            print(f"error: {e}", file=sys.stderr)
            sys.exit(2)

    return wrapper


def config_choices() -> dict[str, str]:
    """The option picked in every config group of this Hydra run (``loss: kl``, ``retarget: on``),
    written into ``results.json`` so tables can group by a default nobody overrode."""
    from hydra.core.hydra_config import HydraConfig

    choices = HydraConfig.get().runtime.choices
    return {k: str(v) for k, v in choices.items() if v is not None and not k.startswith("hydra")}
