"""The protocol's scenes are kept apart: ``split=final`` only under a committed protocol, from
committed code, and no committed record evaluated it outside one."""

import subprocess
from pathlib import Path

import pytest

from mtpi.core.errors import UserError
from mtpi.core.paths import REPO
from mtpi.core.records import find_records
from mtpi.core.seeds import SPLITS, scene_seed
from mtpi.evaluation.config import EvalConfig
from mtpi.evaluation.protocol import PROTOCOLS, check_protocol


def git(root: Path, *args: str) -> str:
    return subprocess.run(
        ["git", "-C", str(root), *args], capture_output=True, text=True, check=True
    ).stdout.strip()


@pytest.fixture
def checkout(tmp_path):
    """A git checkout with an mtpi/ folder and a committed protocol ``grid``."""
    (tmp_path / "mtpi").mkdir()
    (tmp_path / "mtpi" / "__init__.py").write_text("")
    (tmp_path / PROTOCOLS).mkdir(parents=True)
    (tmp_path / PROTOCOLS / "grid.md").write_text("# grid\n")
    git(tmp_path, "init", "-q")
    git(tmp_path, "add", ".")
    git(tmp_path, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "protocol")
    return tmp_path


def code(root: Path, dirty=False) -> dict:
    return {"path": str(root / "mtpi"), "commit": git(root, "rev-parse", "HEAD"), "dirty": dirty}


def test_final_scenes_are_a_stream_of_their_own():
    seeds = {s: {scene_seed(0, s, i) for i in range(200)} for s in SPLITS}
    assert len(seeds["final"]) == 200
    assert not seeds["final"] & (seeds["dev"] | seeds["test"])


def test_final_split_needs_a_protocol():
    with pytest.raises(UserError, match="evaluate.protocol=NAME"):
        EvalConfig(split="final")
    assert check_protocol("dev", None, {}) is None  # exploratory: dev and test
    assert check_protocol("test", None, {}) is None


def test_a_committed_protocol_from_clean_code_is_recorded(checkout):
    entry = check_protocol("final", "grid", code(checkout))
    assert entry == {
        "name": "grid",
        "file": str(PROTOCOLS / "grid.md"),
        "commit": git(checkout, "rev-parse", "HEAD"),
    }


def test_protocol_refusals(checkout):
    with pytest.raises(UserError, match="no docs/results/protocols/other.md"):
        check_protocol("final", "other", code(checkout))
    with pytest.raises(UserError, match="uncommitted changes"):
        check_protocol("final", "grid", code(checkout, dirty=True))
    (checkout / PROTOCOLS / "grid.md").write_text("# grid, changed after the commit\n")
    with pytest.raises(UserError, match="not committed as it is"):
        check_protocol("final", "grid", code(checkout))
    (checkout / PROTOCOLS / "draft.md").write_text("# drawer\n\n**Status: draft**\n")
    git(checkout, "add", ".")
    git(checkout, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "draft")
    with pytest.raises(UserError, match="draft.md is a draft"):
        check_protocol("final", "draft", code(checkout))
    (checkout / PROTOCOLS / "late.md").write_text("# never committed\n")
    with pytest.raises(UserError, match="not committed as it is"):
        check_protocol("final", "late", code(checkout))


def test_no_committed_record_evaluated_final_outside_a_protocol():
    """Every committed evaluation on the ``final`` stream names a protocol file of this
    repository, ran from committed code, and lies in that protocol's record folder."""
    for path, record in find_records(REPO / "analysis" / "results", "eval"):
        if (record.get("metrics") or {}).get("split") != "final":
            continue
        protocol = record.get("protocol") or {}
        assert protocol.get("name"), f"{path}: evaluated split=final without a protocol"
        assert (REPO / protocol["file"]).is_file(), path
        assert record["code"]["dirty"] is False, path
        folder = path.relative_to(REPO / "analysis" / "results").parts[0]
        assert folder.startswith(protocol["name"]), f"{path}: not in {protocol['name']}'s record"
