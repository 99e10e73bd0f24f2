"""results.json records: one writer and reader, a header with kind and version, the committed
records (written before the header) read as the kind they are."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from mtpi.core.errors import UserError
from mtpi.core.records import (
    KINDS,
    MIGRATIONS,
    VERSION,
    find_records,
    finished,
    read_record,
    write_record,
)

ROOT = Path(__file__).resolve().parents[1]


def test_a_record_reads_back_with_its_header_and_leaves_no_temporary_file(tmp_path):
    record = {"status": "ok", "metrics": {"failed_episodes": []}, "overrides": ["seed=1"]}
    path = write_record(tmp_path / "run", "collect", record)
    assert read_record(path) == {"kind": "collect", "version": VERSION, **record}
    assert [p.name for p in path.parent.iterdir()] == ["results.json"]
    assert finished(tmp_path / "run") and not finished(tmp_path / "elsewhere")


def test_a_finished_record_without_its_fields_is_not_written(tmp_path):
    with pytest.raises(ValueError, match=r"finished eval record lacks \['policy', 'trained'\]"):
        write_record(tmp_path, "eval", {"status": "ok", "metrics": {}})
    with pytest.raises(ValueError, match="kind 'evaluation'"):
        write_record(tmp_path, "evaluation", {"status": "failed"})
    write_record(tmp_path, "eval", {"status": "failed", "error": "boom"})  # unfinished: any
    assert not (tmp_path / "results.json").read_text().count("metrics")


def test_a_cut_record_is_unreadable_and_a_newer_one_is_one_line(tmp_path):
    (tmp_path / "results.json").write_text('{"status": "ok", "metr')
    assert read_record(tmp_path / "results.json") is None and not finished(tmp_path)
    (tmp_path / "results.json").write_text(json.dumps({"version": VERSION + 1, "status": "ok"}))
    with pytest.raises(UserError, match=f"version {VERSION + 1} record, newer"):
        read_record(tmp_path / "results.json")


def test_the_committed_records_read_as_the_kind_each_file_is():
    """Written before the header: a job's results.json is its entry point's (Hydra's job name:
    mtpi.run, mtpi.eval or mtpi.train); eval/ holds the evaluation's."""
    found = find_records(ROOT / "analysis" / "results")
    assert len(found) > 50
    kinds = set()
    for path, record in found:
        if path.parent.name in ("train", "eval"):
            want = path.parent.name
        elif (path.parent / ".hydra" / "hydra.yaml").exists():
            hydra = yaml.safe_load((path.parent / ".hydra" / "hydra.yaml").read_text())
            want = hydra["hydra"]["job"]["name"]
        else:
            continue  # a benchmark's own runs
        assert record["kind"] == want, path
        kinds.add(want)
    # an archive of mtpi.run keeps a training's metrics.jsonl, not its record; a sweep of
    # mtpi.train jobs (keypoint_probe_drawer) keeps theirs
    assert kinds == {"run", "eval", "train"}


def test_a_finished_record_of_an_older_version_reads_with_the_fields_added_since(tmp_path):
    """Each migration step fills what a record from before its field meant; a field a record
    has is kept, and an unfinished record is read as written."""
    old = {"status": "ok", "policy": "p", "metrics": {"episodes": [], "split": "test"}}
    (tmp_path / "results.json").write_text(json.dumps(old))  # version 0, no header
    record = read_record(tmp_path / "results.json")
    assert record["kind"] == "eval" and record["version"] == 0
    assert record["metrics"] == {"episodes": [], "split": "test", "task_revision": 1}
    assert record["trained"] == {} and record["code"] is None and record["protocol"] is None
    assert record["machine"] == {"torch_version": None, "cpu_capability": None, "cpu": None}
    run = {"status": "ok", "metrics": {}, "train": {"steps": 1}, "eval_results": "e", "wall_s": {}}
    (tmp_path / "results.json").write_text(json.dumps({"kind": "run", "version": 2, **run}))
    record = read_record(tmp_path / "results.json")
    assert record["core_s"] == {} and record["train"]["cpu"] is None
    assert "code" not in record["train"]  # version 2 records have it: not filled
    (tmp_path / "results.json").write_text(json.dumps({"status": "ok", "metrics": {}}))
    assert "train" not in read_record(tmp_path / "results.json")  # no part to fill: left out
    failed = {"kind": "eval", "version": 1, "status": "failed", "error": "boom"}
    (tmp_path / "results.json").write_text(json.dumps(failed))
    assert read_record(tmp_path / "results.json") == failed


def test_the_migration_steps_are_one_per_version_up_to_this_one():
    versions = [m.version for m in MIGRATIONS]
    assert versions == list(range(2, VERSION + 1))
    assert all(set(m.fields) <= set(KINDS) for m in MIGRATIONS)


def test_every_committed_record_reads_with_the_fields_of_this_version():
    """After migration a finished record has every field any step adds (so the sweep tables
    read them without defaults of their own)."""
    for path, record in find_records(ROOT / "analysis" / "results"):
        if record.get("status") != "ok":
            continue
        for step in MIGRATIONS:
            for field in step.fields.get(record["kind"], {}):
                node = record
                for key in field.split("."):
                    assert key in node, (path, field)
                    node = node[key]
