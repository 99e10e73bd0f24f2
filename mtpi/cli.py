"""Plumbing of the ``python -m mtpi.X`` entry points: one decorator that registers the config
schemas, runs Hydra and turns user errors into one line and exit code 2; what Hydra knows of
the run (its directory, the overrides given, the option picked in each group)."""

from __future__ import annotations

import functools
import sys


def one_line_errors(fn):
    """Turn known user errors into ``error: ...`` on stderr and exit code 2."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        from mtpi.core.errors import UserError

        try:
            return fn(*args, **kwargs)
        except UserError as e:
            print(f"error: {e}", file=sys.stderr)
            sys.exit(2)

    return wrapper


def entry_point(config_name: str):
    """``@entry_point("train")`` on ``main(cfg)``: a ``main()`` that composes ``conf/train.yaml``
    with the command line's overrides and calls it (schemas registered at call time, not import)."""

    def decorate(fn):
        import hydra

        composed = hydra.main(config_path="../conf", config_name=config_name, version_base="1.3")(
            one_line_errors(fn)
        )

        @functools.wraps(fn)
        def main():
            from mtpi.config import register

            register()
            return composed()

        return main

    return decorate


def run_dir() -> str:
    """This Hydra run's output directory."""
    from hydra.core.hydra_config import HydraConfig

    return HydraConfig.get().runtime.output_dir


def hydra_overrides() -> list[str]:
    """The overrides given on the command line (``loss=kl``, ``data.human_demos=50``)."""
    from hydra.core.hydra_config import HydraConfig

    return list(HydraConfig.get().overrides.task)


def config_choices() -> dict[str, str]:
    """The option picked in every config group of this Hydra run (``loss: kl``, ``retarget: on``),
    written into ``results.json`` so tables can group by a default nobody overrode."""
    from hydra.core.hydra_config import HydraConfig

    choices = HydraConfig.get().runtime.choices
    return {k: str(v) for k, v in choices.items() if v is not None and not k.startswith("hydra")}
