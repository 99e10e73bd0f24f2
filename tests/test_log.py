"""Library messages (``mtpi.core.log``): shown by the entry points as plain lines, information on
stdout and warnings on stderr, once each; and every module that logs reaches the ``mtpi`` logger,
including one run as ``python -m`` (where ``__name__`` is ``"__main__"``)."""

from __future__ import annotations

import logging
import re
from pathlib import Path

import mtpi
from mtpi.core.log import show_messages


def test_information_goes_to_stdout_and_warnings_to_stderr_once(capsys):
    show_messages()
    show_messages()  # a second entry point in the same process adds nothing
    logging.getLogger("mtpi.some.module").info("collected 3 episodes")
    logging.getLogger("mtpi.other").warning("exploratory evaluation")
    out, err = capsys.readouterr()
    assert out == "collected 3 episodes\n" and err == "warning: exploratory evaluation\n"


def test_a_module_run_as_a_command_names_its_logger():
    """``getLogger(__name__)`` in a module with a ``__main__`` block logs to ``__main__``, outside
    ``mtpi``, when run as ``python -m``: its messages would vanish (the campaign's did)."""
    package = Path(mtpi.__file__).parent
    wrong = [
        str(f.relative_to(package))
        for f in package.rglob("*.py")
        if "getLogger(__name__)" in (text := f.read_text())
        and re.search(r'^if __name__ == "__main__":', text, re.M)
    ]
    assert wrong == []
