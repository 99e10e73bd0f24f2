"""The tasks: one folder each (``lift/``, ``serve/``, ``drawer/``). A folder's ``__init__.py``
declares the task (``SPEC``, a ``TaskSpec``: simulator-free) and its ``env.py`` holds its
behaviour (an ``MtpiEnv`` subclass: the scene, the scripted ``plan``, the ``Outcome`` tracker).
A new folder here and a ``conf/task/NAME.yaml`` make a new task (docs/extending.md).

    task_names()               # ("drawer", "lift", "serve"), nothing simulated
    spec = task_spec("lift")   # its TaskSpec; an unknown name is a ValueError naming the choices
    env = make_env("lift", "robot")
"""

from __future__ import annotations

import functools
import importlib
import pkgutil

from mtpi.sim.tasks.spec import CameraSpec, TaskSpec

__all__ = ["CameraSpec", "TaskSpec", "env_class", "make_env", "task_names", "task_spec"]


@functools.cache
def _specs() -> dict[str, TaskSpec]:
    """Every task folder's ``SPEC``, by name (the folder's name)."""
    specs = {}
    for found in pkgutil.iter_modules(__path__):
        if not found.ispkg:
            continue
        spec = importlib.import_module(f"{__name__}.{found.name}").SPEC
        if spec.name != found.name:
            raise RuntimeError(f"mtpi/sim/tasks/{found.name} declares task {spec.name!r}")
        specs[spec.name] = spec
    return specs


def task_names() -> tuple[str, ...]:
    """The tasks there are, sorted."""
    return tuple(sorted(_specs()))


def task_spec(name: str) -> TaskSpec:
    """The declaration of task ``name`` (ValueError naming the tasks if there is none)."""
    try:
        return _specs()[name]
    except KeyError:
        raise ValueError(
            f"unknown task {name!r}; choose one of {', '.join(task_names())}"
        ) from None


def env_class(name: str) -> type:
    """Task ``name``'s environment class (imports robosuite)."""
    return getattr(importlib.import_module(f"{__name__}.{name}.env"), task_spec(name).env)


def make_env(task: str, embodiment: str, **kwargs):
    """Build a task environment (an ``MtpiEnv``); ``kwargs`` go to ``MtpiEnv`` / robosuite."""
    return env_class(task)(embodiment=embodiment, **kwargs)
