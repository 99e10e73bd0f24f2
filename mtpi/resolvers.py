"""The ``${mtpi.*:...}`` resolvers of the configs, in one place: ``mtpi.store`` (a collect
config's cached store, ``mtpi.data.store_key``), ``mtpi.job_dir`` (a sweep job's folder name) and
``mtpi.with_val`` (``collect.robot.num_episodes: ${mtpi.with_val:10}``: a store that trains on
10 demos beside the run's ``data.val_demos`` validation episodes).
Registered when this module is imported (``mtpi.cli`` and ``mtpi.config.register`` do)."""

from __future__ import annotations

import hashlib

from omegaconf import OmegaConf

from mtpi.core.overrides import split_override


def job_dir(params, overrides) -> str:
    """``hydra.sweep.subdir`` of a sweep job: its values of the sweep file's parameters
    (``data.human_demos=0,data.robot_demos=5,experiment=quickstart,seed=0``), then, if the
    command line gave other overrides, a hash of them (``_1f3a9c2e``): the same command gives the
    same folders (so a relaunch resumes them), other overrides (or a key swept on the command
    line) other folders, and no name grows past the file system's limit."""
    keys = set(params or {})
    cell = sorted(o for o in overrides if split_override(o)[0] in keys)
    rest = sorted(o for o in overrides if o not in cell)
    name = ",".join(cell) or "job"
    if rest:
        name += "_" + hashlib.sha256("\n".join(rest).encode()).hexdigest()[:8]
    return name.replace("/", "_")


def with_val(n, *, _root_) -> int:
    """Episodes a store must hold to train on ``n`` demos beside the validation pool of the
    run's ``data.val_demos`` (``mtpi.data.config.episodes_needed``)."""
    from mtpi.data.config import episodes_needed

    return episodes_needed(int(n), int(_root_.data.val_demos))


def register_resolvers() -> None:
    """The ``${mtpi.*:...}`` resolvers of the configs; at import, so that the worker processes
    of a launcher (joblib, submitit) have them when they resolve their job's config."""
    from mtpi.data.store_key import register_resolver

    register_resolver()
    if not OmegaConf.has_resolver("mtpi.job_dir"):
        OmegaConf.register_new_resolver("mtpi.job_dir", job_dir)
    if not OmegaConf.has_resolver("mtpi.with_val"):
        OmegaConf.register_new_resolver("mtpi.with_val", with_val)


register_resolvers()  # at import: a launcher's worker process imports this with mtpi.cli
