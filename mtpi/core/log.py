"""What mtpi's library code tells the user goes through ``logging``: each module logs to
``log = logging.getLogger(__name__)`` under the ``mtpi`` logger (a module that is also run as
``python -m`` names itself: there ``__name__`` is ``"__main__"``). The entry points show it
(``show_messages``) as plain lines, as a command's own output: information on stdout, warnings
on stderr as ``warning: ...``. A program that imports mtpi decides for itself (nothing is shown
below WARNING until it configures logging); ``logging.getLogger("mtpi").setLevel(logging.WARNING)``
quietens an entry point's information lines."""

from __future__ import annotations

import logging
import sys


class _Console(logging.Handler):
    """Each record as one plain line on the streams of the moment (``sys.stdout`` / ``stderr``
    looked up at each message, so a redirected stream receives it)."""

    def emit(self, record: logging.LogRecord) -> None:
        try:
            message = self.format(record)
            if record.levelno >= logging.WARNING:
                print(f"{record.levelname.lower()}: {message}", file=sys.stderr, flush=True)
            else:
                print(message, file=sys.stdout, flush=True)
        except Exception:  # as logging's own handlers: a broken stream does not end the run
            self.handleError(record)


def show_messages() -> None:
    """Show the ``mtpi`` logger's information and warnings on the console (once per process;
    not passed on to the root logger, so Hydra's handlers do not print them a second time)."""
    logger = logging.getLogger("mtpi")
    if any(isinstance(h, _Console) for h in logger.handlers):
        return
    logger.addHandler(_Console())
    logger.setLevel(logging.INFO)
    logger.propagate = False
