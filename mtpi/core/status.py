"""A run folder's state, as its ``results.json`` says (``status``: ok, failed, skipped, ...)."""

from __future__ import annotations

import json
from pathlib import Path


def finished(run_dir: str | Path) -> bool:
    """Whether the run in ``run_dir`` ended well (``results.json`` with ``status: ok``)."""
    try:
        return json.loads((Path(run_dir) / "results.json").read_text()).get("status") == "ok"
    except (FileNotFoundError, json.JSONDecodeError):
        return False
