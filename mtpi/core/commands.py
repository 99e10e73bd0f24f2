"""The frame of the argparse entry points (analysis, studies, benchmarks): a parser whose help is
the module's docstring, the library's messages shown, and bad input as one line on stderr with
exit code 2.

    def main(argv=None):
        p = command_parser(__doc__)
        p.add_argument("sweep")
        a = p.parse_args(argv)
        with bad_input_exits():
            table = sweep_table(a.sweep)  # a UserError / missing file: "error: ...", exit 2
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from contextlib import contextmanager

from mtpi.core.errors import UserError, exit_with_error
from mtpi.core.log import show_messages


def command_parser(doc: str | None) -> argparse.ArgumentParser:
    """An argument parser whose ``--help`` prints ``doc`` (a module docstring) as written; the
    library's messages are shown from here on (``mtpi.core.log``)."""
    show_messages()
    return argparse.ArgumentParser(description=doc, formatter_class=argparse.RawTextHelpFormatter)


@contextmanager
def bad_input_exits(*also: type[Exception]) -> Iterator[None]:
    """Inside: a ``UserError``, a missing file or one of ``also`` ends the command with
    ``error: MESSAGE`` and exit code 2 (argparse's own code for bad arguments)."""
    try:
        yield
    except (UserError, FileNotFoundError, *also) as e:
        exit_with_error(str(e).strip("'\""))
