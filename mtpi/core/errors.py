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
