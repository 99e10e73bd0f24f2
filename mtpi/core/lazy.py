"""A package's exports imported on first use, so importing one light module of it (a
``config.py``) does not pull in its heavy ones (torch, the simulator).

    __getattr__ = lazy_exports(__name__, {"TrackController": "tracks_to_actions"})
"""

from __future__ import annotations

import importlib


def lazy_exports(package: str, exports: dict[str, str]):
    """A module ``__getattr__`` that returns ``exports[name]`` (a submodule of ``package``)'s
    ``name``; any other name is an AttributeError, as without it."""

    def __getattr__(name: str):
        if name not in exports:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(f"{package}.{exports[name]}"), name)

    return __getattr__
