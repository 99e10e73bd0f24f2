"""The one exception type for bad input: entry points print it as ``error: ...`` and exit 2."""

import sys
from typing import NoReturn


class UserError(Exception):
    """Bad input from the user (a config value, a path, a file): one line that says what to do."""


def exit_with_error(message: str) -> NoReturn:
    """What an argparse entry point does with a ``UserError`` or a missing input: ``error: ...``
    on stderr and exit code 2, as the Hydra entry points do (``mtpi.cli.one_line_errors``)."""
    print(f"error: {message}", file=sys.stderr)
    raise SystemExit(2)


def unknown_option(group: str, name: str, options) -> str:
    """The one line for an option a config group does not have (``task=nope``)."""
    return f"{group}={name}: {group} has no option {name!r} (its options: {', '.join(options)})"


def unknown_key(given: str, node: str, key: str, keys, hint: str = "") -> str:
    """The one line for a key a config node does not have (``trainer.stepz=3``)."""
    listed = ", ".join(map(str, keys)) or "none"
    return f"{given}: {node} has no key {key!r} (its keys: {listed}{f'; {hint}' if hint else ''})"
