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
their kind inferred from their fields. A finished record of an older version reads as one of
this version: ``MIGRATIONS`` has a step per field added since, each filling the field with
what a record from before it meant (so readers need no "before X existed" defaults). Written
through a temporary file and a rename, so a kill never leaves half a record.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import os
from pathlib import Path

from mtpi.core.errors import UserError

KINDS = ("run", "train", "eval", "collect", "open_loop")
REQUIRED = {  # fields of a finished (status ok) record of each kind
    "run": ("metrics", "train", "eval_results", "wall_s"),
    "train": ("metrics", "steps", "checkpoint", "diagnostics"),
    "eval": ("metrics", "policy", "trained"),
    "collect": ("metrics",),
    "open_loop": ("metrics", "runs", "stores"),
}
FILENAME = "results.json"


def _set(record: dict, path: str, value) -> None:
    """``record[a][b]... = value`` along the dotted ``path``, unless the field is there (or a
    part it belongs to is not: nothing to fill)."""
    *parents, name = path.split(".")
    for key in parents:
        record = record.get(key)
        if not isinstance(record, dict):
            return
    record.setdefault(name, copy.deepcopy(value))


@dataclasses.dataclass(frozen=True)
class Migration:
    """Finished records have kept ``fields`` since ``version``: one of an older version (or of
    a version before the field was counted) gets each, as what a record from before it meant.
    ``fields``: kind -> dotted path -> value."""

    version: int
    what: str
    fields: dict[str, dict]

    def apply(self, record: dict) -> None:
        for path, value in self.fields.get(record["kind"], {}).items():
            _set(record, path, value)


# version 1: the header (``kind``, ``version``); each later version, a field finished records
# have since (``train.X``: the training part of an ``mtpi.run`` record)
_PROVENANCE = {"code": None, "torch_version": None, "cpu_capability": None}
MIGRATIONS = (
    Migration(
        2,
        "the checkout, torch and the CPU instruction set (None: not kept)",
        {"eval": {"code": None}, "train": _PROVENANCE,
         "run": {f"train.{k}": v for k, v in _PROVENANCE.items()}},
    ),
    Migration(3, "CPU seconds per stage ({}: not measured)", {"run": {"core_s": {}}}),
    Migration(4, "the test scenes' split (the dev stream before)",
              {"eval": {"metrics.split": "dev"}}),
    Migration(5, "what the checkpoint was trained on ({}: not kept)", {"eval": {"trained": {}}}),
    Migration(6, "where it was evaluated (not kept)",
              {"eval": {"machine": {"torch_version": None, "cpu_capability": None}}}),
    Migration(7, "the scene's revision (1 before it was kept)",
              {"eval": {"metrics.task_revision": 1}}),
    Migration(8, "the protocol evaluated under (None: exploratory)", {"eval": {"protocol": None}}),
    Migration(9, "the CPU's model (None: not kept)",
              {"eval": {"machine.cpu": None}, "train": {"cpu": None}, "run": {"train.cpu": None}}),
)  # fmt: skip
VERSION = MIGRATIONS[-1].version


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
    return migrate(record)


def migrate(record: dict) -> dict:
    """``record`` (with its header) as one of this ``VERSION``: a finished record gets the
    fields added since its version (its header keeps the version it was written at)."""
    if record.get("status") == "ok":
        for step in MIGRATIONS:
            if step.version > record["version"]:
                step.apply(record)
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
