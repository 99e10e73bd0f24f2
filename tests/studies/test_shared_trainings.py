"""Jobs of one record that trained as a job of another (mtpi.studies.shared_trainings): logs
matched exactly, clocks and cut lines aside, successes counted per direction; and the committed
table against the records it was generated from."""

from __future__ import annotations

import json
from pathlib import Path

from mtpi.studies.shared_trainings import shared_trainings
from tests.cli import run_cli

ROOT = Path(__file__).resolve().parents[2]


def write_job(job: Path, rows: list[dict], successes: list[tuple[str, bool]] = ()) -> None:
    """A sweep job folder: its overrides, its training log (``rows`` then a line cut by a kill)
    and an evaluation whose episodes have these (direction, success)."""
    (job / ".hydra").mkdir(parents=True)
    (job / ".hydra" / "overrides.yaml").write_text("- seed=0\n")
    (job / "train").mkdir()
    lines = [json.dumps(r) for r in rows] + ['{"step": 9, "val/robot/tra']
    (job / "train" / "metrics.jsonl").write_text("\n".join(lines) + "\n")
    episodes = [
        {"index": i, "seed": i, "success": ok, "outcome": "success" if ok else "pushed_short",
         "length_steps": 10, "task_info": {"direction": d}}
        for i, (d, ok) in enumerate(successes)
    ]  # fmt: skip
    (job / "eval").mkdir()
    record = {"kind": "eval", "version": 1, "status": "ok", "metrics": {"episodes": episodes}}
    (job / "eval" / "results.json").write_text(json.dumps(record))


LOG = [
    {"step": 1, "time_s": 1.0, "train/loss": 0.5},
    {"step": 2, "time_s": 2.0, "train/loss": 0.25, "val/robot/track_px": 3.0},
]


def test_a_job_is_matched_only_by_an_equal_log(tmp_path):
    """``a`` equals ``x`` but for its clocks (another machine's speed): matched; ``b`` differs
    from ``y`` in one value's last digit: not matched; ``z`` resumed at step 2 (that step
    logged twice, its values split over the two lines) is still ``x``'s twin."""
    record, other = tmp_path / "final", tmp_path / "dev"
    write_job(record / "a", LOG, [("left", True), ("left", False), ("right", True)])
    write_job(record / "b", [LOG[0], LOG[1] | {"val/robot/track_px": 3.0000000001}])
    fast = [r | {"time_s": r["time_s"] / 2, "train/samples_per_s": 99.0} for r in LOG]
    write_job(other / "x", fast, [("left", False), ("right", True)])
    write_job(other / "y", LOG[:1])
    resumed = [LOG[0], {"step": 2, "train/loss": 0.25}, {"step": 2, "val/robot/track_px": 3.0}]
    write_job(record / "z", resumed)
    table = shared_trainings(record, [other], by="direction").set_index("job")
    assert list(table.index) == ["a", "z"]
    assert table.loc["a", "same training"] == "dev/x" and table.loc["a", "steps"] == 2
    assert table.loc["a", "here: left"] == "1/2" and table.loc["a", "here: right"] == "1/1"
    assert table.loc["a", "there: left"] == "0/1" and table.loc["a", "there: right"] == "1/1"


def test_a_missing_record_is_one_line_and_exit_2(tmp_path):
    done = run_cli("mtpi.studies.shared_trainings", str(tmp_path / "nope"), str(tmp_path))
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        f"error: {tmp_path / 'nope'} is not a folder: name a sweep record"
    ]


def test_the_committed_table_is_what_its_records_generate():
    from mtpi.analysis.report import markdown_table

    results = ROOT / "analysis" / "results"
    committed = (results / "drawer_final_shared" / "table.md").read_text()
    command = committed.splitlines()[0].split("python -m mtpi.studies.shared_trainings ")[1]
    args = command.removesuffix("; do not edit -->").split()
    by = args[args.index("--by") + 1]
    record, *others = [ROOT / a for a in args[: args.index("--by")]]
    table = shared_trainings(record, others, by=by)
    assert len(table) >= 6  # the dev study's five palm models and demo_style_mini's ACT
    assert markdown_table(table) in committed
