"""Running an entry point (``python -m mtpi.X``) from a test."""

from __future__ import annotations

import contextlib
import importlib
import io
import os
import subprocess
import sys

from hydra.core.global_hydra import GlobalHydra
from hydra.core.hydra_config import HydraConfig


def run_cli(module: str, *args: str, cwd=None):
    """``python -m MODULE ARGS`` in this process, as a ``subprocess.CompletedProcess``
    (returncode, stdout, stderr): the entry point's own code, without the 5-10 s that a new
    interpreter and its imports cost on 2 cores. ``cwd``: the working directory meanwhile."""
    out, err, code = io.StringIO(), io.StringIO(), 0
    argv, here = sys.argv, os.getcwd()
    sys.argv = [module, *args]
    try:
        if cwd is not None:
            os.chdir(cwd)
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                returned = importlib.import_module(module).main()
                code = returned if isinstance(returned, int) else 0
            except SystemExit as e:
                code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
                if not isinstance(e.code, int | None):
                    print(e.code, file=sys.stderr)
    finally:
        sys.argv = argv
        os.chdir(here)
        GlobalHydra.instance().clear()  # as a fresh interpreter would find it
        HydraConfig.instance().cfg = None
    return subprocess.CompletedProcess([module, *args], code, out.getvalue(), err.getvalue())
