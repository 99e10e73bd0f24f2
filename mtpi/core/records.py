"""``results.json``: the record every entry point leaves in its run folder, written and read
here only.

    write_record(folder, "eval", {"status": "ok", "metrics": ..., ...})
    record = read_record(folder / "results.json")   # None: missing or cut short by a kill

A record is a JSON object with a header (``kind``, ``version``, ``status``) and the fields its
kind requires once ``status`` is ``ok``:

- ``run`` (``mtpi.run``): ``metrics`` (success rate + the training's validation metrics),
  ``train`` (steps, checkpoint, machine, code, data, diagnostics), ``eval_results`` (the
  evaluation's record, relative to the run folder), ``wall_s``, ``core_s``; a ``skipped`` or
  ``failed`` run has ``reason`` / ``error`` instead;
- ``train`` (``mtpi.train``, ``train/`` of a run): ``metrics``, ``steps``, ``checkpoint``,
  ``diagnostics``, ``code`` and the machine;
- ``eval`` (``mtpi.eval``, ``eval/`` of a run): ``metrics`` (episodes, rates, timings, split),
  ``policy``, ``trained`` (the checkpoint's seed and demo counts), ``machine``, ``code``;
- ``collect`` (``mtpi.collect``): ``metrics`` (the collection summary);
- ``open_loop`` (``mtpi.studies.open_loop``): ``metrics`` (the table's rows), ``runs`` and
  ``stores`` (what was measured on what).

Every kind also carries ``overrides`` and ``choices`` (the Hydra config-group choices, so
tables group by defaults nobody overrode). Records from before the header (version 0) read as
their kind inferred from their fields. Written through a temporary file and a rename, so a
kill never leaves half a record.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from mtpi.core.errors import UserError

VERSION = 1
KINDS = ("run", "train", "eval", "collect", "open_loop")
REQUIRED = {  # fields of a finished (status ok) record of each kind
    "run": ("metrics", "train", "eval_results", "wall_s"),
    "train": ("metrics", "steps", "checkpoint", "diagnostics"),
    "eval": ("metrics", "policy", "trained"),
    "collect": ("metrics",),
    "open_loop": ("metrics", "runs", "stores"),
}
FILENAME = "results.json"


def write_record(folder: str | Path, kind: str, record: dict) -> Path:
    """Write ``folder/results.json``: ``record`` under the header of ``kind``. A finished
    record missing a field its kind requires is a bug here, not bad input: ValueError."""
    if kind not in KINDS:
        raise ValueError(f"record kind {kind!r} is not one of {KINDS}")
    missing = [f for f in REQUIRED[kind] if f not in record] if record["status"] == "ok" else []
    if missing:
        raise ValueError(f"a finished {kind} record lacks {missing}")
    path = Path(folder) / FILENAME
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{FILENAME}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps({"kind": kind, "version": VERSION, **record}, indent=2))
    os.replace(tmp, path)
    return path


def infer_kind(record: dict) -> str:
    """The kind of a version-0 record (written before the header), from its fields."""
    if "eval_results" in record or ("wall_s" in record and "train" in record):
        return "run"
    if "diagnostics" in record or "steps" in record:
        return "train"
    if "policy" in record or "trained" in record or "machine" in record:
        return "eval"
    metrics = record.get("metrics") or {}
    if "episodes" in metrics:
        return "eval"
    return "collect" if "failed_episodes" in metrics else "run"


def read_record(path: str | Path) -> dict | None:
    """The record at ``path`` (a ``results.json``) with its header; None when it is missing or
    cut short. One written by a newer mtpi is a one-line ``UserError``."""
    try:
        record = json.loads(Path(path).read_text())
    except (FileNotFoundError, json.JSONDecodeError):
        return None
    if not isinstance(record, dict):
        return None
    version = record.get("version", 0)
    if version > VERSION:
        raise UserError(
            f"{path} is a version {version} record, newer than this mtpi reads ({VERSION}): "
            "upgrade mtpi"
        )
    if version == 0:
        record = {"kind": infer_kind(record), "version": 0, **record}
    return record


def find_records(root: str | Path, kind: str | None = None) -> list[tuple[Path, dict]]:
    """``(path, record)`` of every readable ``results.json`` below ``root`` (of ``kind`` only,
    if given), sorted by path."""
    found = []
    for path in sorted(Path(root).rglob(FILENAME)):
        record = read_record(path)
        if record is not None and (kind is None or record["kind"] == kind):
            found.append((path, record))
    return found


def finished(folder: str | Path) -> bool:
    """Whether the run in ``folder`` ended well (its record's ``status`` is ``ok``)."""
    record = read_record(Path(folder) / FILENAME)
    return record is not None and record.get("status") == "ok"
