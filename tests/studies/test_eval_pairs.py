"""Two evaluations of the same models compared scene by scene (mtpi.studies.eval_pairs): its
counts against hand-made records, its refusal of other scenes, and the committed table against
the records it was generated from."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mtpi.core.errors import UserError
from mtpi.studies.eval_pairs import pair_table, paired_episodes

ROOT = Path(__file__).resolve().parents[2]


def episode(index, success, outcome, length, direction="left", held=False):
    return {"index": index, "seed": 100 + index, "success": success, "outcome": outcome,
            "length_steps": length, "task_info": {"direction": direction},
            "trace": [{"step": 0, "out_of_reach": held}]}  # fmt: skip


def write_eval(path: Path, episodes) -> None:
    path.mkdir(parents=True)
    record = {"kind": "eval", "version": 1, "status": "ok", "metrics": {"episodes": episodes}}
    (path / "results.json").write_text(json.dumps(record))


def test_scenes_are_paired_by_job_and_counted(tmp_path):
    """Job a: scene 0 kept, scene 1 gained (a held plan, then success), scene 2 lost; job b only
    in BASE is left out; a right push that took other steps differs in path only."""
    base, other = tmp_path / "base", tmp_path / "other"
    write_eval(base / "a" / "eval", [
        episode(0, True, "success", 100), episode(1, False, "never_touched", 600),
        episode(2, True, "success", 120), episode(3, True, "success", 90, "right"),
    ])  # fmt: skip
    write_eval(base / "b" / "eval", [episode(0, True, "success", 100)])
    write_eval(other / "a", [
        episode(0, True, "success", 100), episode(1, True, "success", 130, held=True),
        episode(2, False, "pushed_short", 600), episode(3, True, "success", 95, "right"),
    ])  # fmt: skip
    pairs = paired_episodes(base, other)
    assert list(pairs["job"].unique()) == ["a"]
    table = pair_table(pairs, ["direction"]).set_index("direction")
    left, right = table.loc["left"], table.loc["right"]
    assert (left["scenes"], left["base"], left["other"]) == (3, 2, 2)
    assert left["base only / other only"] == "1 / 1" and left["McNemar p"] == 1.0
    assert (left["paths differ"], left["held out of reach"]) == (2, 1)
    assert left["outcomes moved"] == "never_touched -> success: 1, success -> pushed_short: 1"
    assert (right["paths differ"], right["outcomes moved"]) == (1, "-")


def test_other_scenes_are_refused(tmp_path):
    write_eval(tmp_path / "base" / "a" / "eval", [episode(0, True, "success", 100)])
    shifted = episode(0, True, "success", 100) | {"seed": 7}
    write_eval(tmp_path / "other" / "a", [shifted])
    with pytest.raises(UserError, match="other scenes"):
        paired_episodes(tmp_path / "base", tmp_path / "other")


def test_the_committed_reach_table_is_what_its_records_generate():
    from mtpi.analysis.report import markdown_table

    results = ROOT / "analysis" / "results"
    committed = (results / "drawer_dev_reach" / "table.md").read_text()
    pairs = paired_episodes(results / "drawer_dev", results / "drawer_dev_reach")
    assert markdown_table(pair_table(pairs, ["direction"])).strip() in committed
