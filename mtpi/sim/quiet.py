"""Keep robosuite's start-up chatter out of mtpi's output, and its real warnings in.

Importing robosuite and building a Panda print ~40 lines that say nothing about this run (no
private macro file, optional robot models and IK not installed, controller parts the Panda has
not got, where the controller config was read from). ``install()`` drops exactly those messages
from robosuite's logger before robosuite is imported; every other robosuite message still shows.
"""

from __future__ import annotations

import logging

ROBOSUITE_LOGGER = "robosuite_logs"
NOISE = (
    "No private macro file found",
    "It is recommended to use a private macro file",
    "To setup, run: python",
    "Could not import robosuite_models",
    "Could not load the mink-based whole-body IK",
    "The config has defined for the controller",
    "Loading controller configuration from",
)


class _DropNoise(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        return not str(record.msg).startswith(NOISE)


def install() -> None:
    """Idempotent; call before ``import robosuite``."""
    logger = logging.getLogger(ROBOSUITE_LOGGER)
    if not any(isinstance(f, _DropNoise) for f in logger.filters):
        logger.addFilter(_DropNoise())
