"""Plumbing of the ``python -m mtpi.X`` entry points: one decorator that registers the config
schemas, runs Hydra and turns user errors into one line and exit code 2; what Hydra knows of
the run (its directory, the overrides given, the option picked in each group)."""

from __future__ import annotations

import contextlib
import functools
import os
import re
import sys
from pathlib import Path

from mtpi import resolvers  # noqa: F401  (registers the ${mtpi.*:...} resolvers, for workers too)
from mtpi.core.paths import CONF, group_options


def one_line_errors(fn):
    """Turn known user errors into ``error: ...`` on stderr and exit code 2. In a sweep the
    error is printed the same way and re-raised, so that Hydra records the job as failed and
    goes on with the next one (the sweep exits non-zero at its end)."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        from hydra.core.hydra_config import HydraConfig
        from hydra.types import RunMode

        from mtpi.core.errors import UserError
        from mtpi.core.log import show_messages

        show_messages()  # here: in a launcher's worker process too
        try:
            return fn(*args, **kwargs)
        except UserError as e:
            print(f"error: {e}", file=sys.stderr)
            if HydraConfig.initialized() and HydraConfig.get().mode == RunMode.MULTIRUN:
                raise
            sys.exit(2)

    return wrapper


def entry_point(config_name: str, aliases: dict[str, str] | None = None):
    """``@entry_point("train")`` on ``main(cfg)``: a ``main()`` that composes ``conf/train.yaml``
    with the command line's overrides and calls it (schemas registered at call time, not import).
    ``aliases``: a group the config mounts elsewhere, by the name a user types (``mtpi.run``'s
    ``control=sixdof`` is ``control@evaluate.control=sixdof``)."""

    def decorate(fn):
        import hydra

        @functools.wraps(fn)
        def main():
            from mtpi.config import register

            register()
            sys.argv[1:] = [expand_alias(a, aliases or {}) for a in sys.argv[1:]]
            refuse_unknown_partition(sys.argv[1:])
            with one_line_config_errors():
                return composed()

        @functools.wraps(fn)
        def job(cfg):
            from mtpi.core.provenance import code_version
            from mtpi.policies.registry import load_plugins

            load_plugins()  # $MTPI_PLUGINS: in each job's process (joblib, submitit) too
            share_cores_with_parallel_jobs()
            code_version()  # read now: the checkout this job started from (a record written
            # an hour later would otherwise name whatever HEAD had moved to by then)
            return fn(cfg)

        # an absolute path: the same tree whether run as ``python -m`` or called in-process
        composed = hydra.main(config_path=str(CONF), config_name=config_name, version_base="1.3")(
            one_line_errors(job)
        )

        return main

    return decorate


@contextlib.contextmanager
def one_line_config_errors():
    """While Hydra runs: a command line it cannot compose (an unknown option ``task=nope``, key
    ``trainer.stepz=3``, group or override syntax, in a sweep's parameters too) is one line
    naming the valid choices, exit 2, instead of Hydra's several lines and exit 1. Hydra has
    no hook for this: its ``run_and_report`` (hydra-core 1.3, private) is wrapped meanwhile.
    ``HYDRA_FULL_ERROR=1`` keeps Hydra's own report."""
    from hydra._internal import utils as hydra_utils
    from hydra.errors import ConfigCompositionException, OverrideParseException

    from mtpi.core.errors import exit_with_error

    report = hydra_utils.run_and_report

    def run_and_report(func):
        def composed():
            try:
                return func()
            except (ConfigCompositionException, OverrideParseException) as e:
                exit_with_error(config_error_line(e))  # SystemExit: past report's except

        return report(composed)

    if os.environ.get("HYDRA_FULL_ERROR") == "1":
        yield
        return
    hydra_utils.run_and_report = run_and_report
    try:
        yield
    finally:
        hydra_utils.run_and_report = report


# Hydra's report of a config file's key that the typed node it merges into has no field for
SCHEMA_KEY_ERROR = (
    r"In '(?P<file>[^']+)': ConfigKeyError raised while composing config:\n"
    r"Key '[^']+' not in '(?P<schema>\w+)'\n\s*full_key: (?P<key>\S+)"
)


def schema_fields() -> dict[str, list[str]]:
    """The fields of each policy schema (``mtpi.config.POLICY_SCHEMAS``), by class name."""
    import dataclasses

    from mtpi.config import POLICY_SCHEMAS

    return {c.__name__: [f.name for f in dataclasses.fields(c)] for c in POLICY_SCHEMAS.values()}


def config_error_line(e: Exception) -> str:
    """Hydra's error on a command line it cannot compose, as one line naming the choices."""
    from hydra.errors import MissingConfigException
    from omegaconf import DictConfig
    from omegaconf.errors import ConfigAttributeError, ConfigKeyError

    from mtpi.core.errors import unknown_key, unknown_option

    text, cause = str(e), e.__cause__
    if isinstance(e, MissingConfigException) and e.options and e.missing_cfg_file:
        group, _, name = e.missing_cfg_file.rpartition("/")
        return unknown_option(group, name, e.options)
    if isinstance(e, MissingConfigException) and text.startswith("Cannot find primary config"):
        dirs = [Path(d) for d in re.findall(r"path=file://(\S+)", text)]  # conf/, --config-dir
        names = sorted({name for d in dirs for name in group_options("", d)})
        return (
            f"--config-name {e.missing_cfg_file}: no such config (the configs: {', '.join(names)})"
        )
    merged = re.match(SCHEMA_KEY_ERROR, text)
    fields = schema_fields().get(merged["schema"]) if merged else None
    if fields is not None:  # a group's yaml sets a key its schema lacks: experiment=quickstart
        # (MT-π's settings) with policy=act
        node, _, name = merged["key"].rpartition(".")
        return unknown_key(f"conf/{merged['file']}.yaml sets {merged['key']}", node, name, fields)
    given = re.search(r"use \+(\S+)$", text, re.M)  # the override as it was typed
    key = re.match(r"Could not override '([^']+)'", text)
    what = given.group(1) if given else (key.group(1) if key else None)
    if key and "Did you mean to override " in text:  # a group mounted elsewhere (style)
        places = text.split("Did you mean to override ", 1)[1].splitlines()[0].rstrip("?")
        places = places.removeprefix("one of ").split(", ")
        group = key.group(1).partition("@")[0]
        return (
            f"{what}: this command has no group {key.group(1)} at the top; give "
            f"{' or '.join(f'{p}=NAME' for p in places)} (NAME: {', '.join(group_options(group))})"
        )
    if key and "No match in the defaults list" in text:
        return f"{what}: this command's defaults have no {key.group(1)} (to add one: +{what})"
    parent = getattr(cause, "parent_node", None)
    if isinstance(cause, ConfigAttributeError | ConfigKeyError) and isinstance(parent, DictConfig):
        node = cause.full_key.rpartition(".")[0] or "the config"
        options = [] if len(parent) else group_options(node)  # eval's policy.X=... alone
        hint = f"give {node}=NAME first, NAME: {', '.join(options)}" if options else ""
        return unknown_key(what or cause.full_key, node, cause.key, parent, hint)
    lines = [ln.strip() for ln in text.splitlines() if ln.strip() and not ln.startswith("See ")]
    if cause is not None and str(cause).strip():
        lines.append(str(cause).strip().splitlines()[0])
    return "; ".join(lines)


def refuse_unknown_partition(argv: list[str]) -> None:
    """A sweep for Slurm (``hydra/launcher=slurm``) naming a partition the cluster does not
    have: one line and exit 2 before anything is submitted (``sinfo`` says which exist)."""
    import shutil
    import subprocess

    if "hydra/launcher=slurm" not in argv or not shutil.which("sinfo"):
        return
    named = [a.split("=", 1)[1] for a in argv if a.startswith("hydra.launcher.partition=")]
    if not named or named[-1] in ("null", ""):
        return  # the cluster's default partition
    done = subprocess.run(["sinfo", "-h", "-o", "%R"], capture_output=True, text=True)
    have = sorted(set(done.stdout.split()))
    if done.returncode == 0 and named[-1] not in have:
        print(
            f"error: hydra.launcher.partition={named[-1]}: this cluster has no such partition;"
            f" it has {', '.join(have) or 'none'} (sinfo)",
            file=sys.stderr,
        )
        sys.exit(2)


def expand_alias(arg: str, aliases: dict[str, str]) -> str:
    """``control=sixdof`` -> ``control@evaluate.control=sixdof`` where ``aliases`` maps
    ``control`` so (``+``, ``~`` and ``++`` prefixes kept); any other argument unchanged."""
    prefix = arg[: len(arg) - len(arg.lstrip("+~"))]
    key, sep, value = arg[len(prefix) :].partition("=")
    if key in aliases and (sep or prefix == "~"):
        return f"{prefix}{aliases[key]}{sep}{value}"
    return arg


def share_cores_with_parallel_jobs() -> None:
    """In a sweep whose launcher runs ``n_jobs`` jobs side by side (``hydra/launcher=joblib``),
    give this job its share of the cores: two torch processes that each use all of them slow
    each other down far more than twice."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.types import RunMode

    from mtpi.core.parallel import available_cores, limit_cores

    hc = HydraConfig.get()
    n_jobs = hc.launcher.get("n_jobs") if hc.mode == RunMode.MULTIRUN else None
    if n_jobs is None or n_jobs == 1:
        return
    cores = available_cores()
    limit_cores(max(1, cores // n_jobs) if n_jobs > 0 else 1)  # joblib: -1 = a job per core


def run_dir() -> str:
    """This Hydra run's output directory."""
    from hydra.core.hydra_config import HydraConfig

    return HydraConfig.get().runtime.output_dir


def hydra_overrides() -> list[str]:
    """The overrides given on the command line (``loss=kl``, ``data.human_demos=50``)."""
    from hydra.core.hydra_config import HydraConfig

    return list(HydraConfig.get().overrides.task)


def sweep_params() -> dict[str, list[str]]:
    """The sweep file's parameters (``hydra.sweeper.params``), key -> its values in order
    (``{}`` outside a sweep)."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.core.override_parser.overrides_parser import OverridesParser

    params = HydraConfig.get().sweeper.get("params") or {}
    parser = OverridesParser.create()
    out = {}
    for key, value in params.items():
        o = parser.parse_override(f"{key}={value}")
        out[key] = list(o.sweep_string_iterator()) if o.is_sweep_override() else [str(value)]
    return out


def config_choices() -> dict[str, str]:
    """The option picked in every config group of this Hydra run (``loss: kl``, ``retarget: on``),
    written into ``results.json`` so tables can group by a default nobody overrode."""
    from hydra.core.hydra_config import HydraConfig

    choices = HydraConfig.get().runtime.choices
    return {k: str(v) for k, v in choices.items() if v is not None and not k.startswith("hydra")}
