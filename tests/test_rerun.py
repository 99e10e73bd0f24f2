"""mtpi.analysis.rerun: a job trained again, compared with its record. The record is a committed
heatmap_cpu job; its rerun is a copy changed where a different training would differ."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from mtpi.analysis.rerun import compare_jobs, main, rerun_markdown
from mtpi.core.errors import UserError

ROOT = Path(__file__).resolve().parents[1]
RECORD = (
    ROOT
    / "analysis/results/heatmap_cpu/data.human_demos=0,data.robot_demos=5,experiment=quickstart,seed=0"
)


def _copy(tmp_path: Path, name: str = "rerun") -> Path:
    return Path(shutil.copytree(RECORD, tmp_path / name))


def _edit_json(path: Path, change) -> None:
    data = json.loads(path.read_text())
    change(data)
    path.write_text(json.dumps(data))


def _edit_log(job: Path, change) -> None:
    log = job / "train" / "metrics.jsonl"
    rows = [json.loads(line) for line in log.read_text().splitlines()]
    for row in rows:
        change(row)
    log.write_text("\n".join(json.dumps(r) for r in rows) + "\n")


def test_a_rerun_that_differs_only_in_its_clock_is_identical(tmp_path):
    rerun = _copy(tmp_path)

    def slower(row):
        for key in ("time_s", "train/samples_per_s", "train/data_fraction"):
            if key in row:
                row[key] *= 2

    _edit_log(rerun, slower)
    c = compare_jobs(RECORD, rerun)
    assert c["identical"] and c["same_path"] == c["scenes"] == 50
    assert c["success"] == (3, 3) and c["agree"] == {
        "both": 3,
        "neither": 47,
        "first only": 0,
        "second only": 0,
    }
    assert "train/samples_per_s" not in c["curves"] and c["curves"]["train/total"]["steps"] == 160
    assert rerun_markdown(RECORD, rerun)[4].startswith("**Identical**")


def test_a_rerun_that_took_another_path_counts_each_difference(tmp_path):
    rerun = _copy(tmp_path)
    episodes = json.loads((RECORD / "eval" / "results.json").read_text())["metrics"]["episodes"]
    failed = next(i for i, e in enumerate(episodes) if not e["success"])
    solved = next(i for i, e in enumerate(episodes) if e["success"])

    def another_path(data):
        eps = data["metrics"]["episodes"]
        eps[failed].update(success=True, outcome="success")  # the rerun solves a failed scene
        eps[solved]["length_steps"] += 1  # and solves a solved one a step later

    _edit_json(rerun / "eval" / "results.json", another_path)

    def drift(row):
        if row["step"] >= 4000 and "train/total" in row:
            row["train/total"] += 1e-6

    _edit_log(rerun, drift)
    c = compare_jobs(RECORD, rerun)
    assert not c["identical"] and c["same_path"] == 48
    assert c["success"] == (3, 4) and c["agree"]["second only"] == 1 and c["agree"]["both"] == 3
    assert c["mcnemar_p"] == pytest.approx(1.0)  # one discordant scene: no evidence either way
    assert c["curves"]["train/total"]["max_abs_diff"] == pytest.approx(1e-6, rel=1e-3)
    assert c["curves"]["train/diffusion"]["max_abs_diff"] == 0
    assert rerun_markdown(RECORD, rerun)[4].startswith("**Not identical**: 2 of 50 scenes")


def test_a_rerun_of_other_overrides_or_scenes_is_refused(tmp_path, capsys):
    other = _copy(tmp_path, "other")
    _edit_json(
        other / "results.json", lambda d: d.update(overrides=[*d["overrides"][:-1], "seed=1"])
    )
    with pytest.raises(UserError, match="different overrides"):
        compare_jobs(RECORD, other)
    scenes = _copy(tmp_path, "scenes")
    _edit_json(
        scenes / "eval" / "results.json",
        lambda d: d["metrics"]["episodes"][0].update(seed=d["metrics"]["episodes"][0]["seed"] + 1),
    )
    with pytest.raises(UserError, match="different scenes"):
        compare_jobs(RECORD, scenes)
    failed = _copy(tmp_path, "failed")
    _edit_json(failed / "results.json", lambda d: d.update(status="failed"))
    with pytest.raises(UserError, match="no finished job"):
        compare_jobs(RECORD, failed)
    with pytest.raises(SystemExit) as stop:
        main([str(RECORD), str(tmp_path / "absent")])
    assert stop.value.code == 2 and "absent holds no job" in capsys.readouterr().err


def test_a_sweep_of_reruns_compares_each_job_with_its_namesake(tmp_path):
    """A rerun record of two jobs: one the record holds (compared), one it does not (listed)."""
    rerun = tmp_path / "rerun_sweep"
    same = _copy(rerun, RECORD.name)
    other = _copy(rerun, "seed=9")
    _edit_json(other / "results.json", lambda d: d.update(overrides=["seed=9"]))
    lines = rerun_markdown(RECORD.parent, rerun)
    assert lines[:3] == [
        f"# rerun_sweep: its jobs trained again, against `{RECORD.parent}`",
        "",
        (f"Not in `{RECORD.parent}` (yet), so not compared:"),
    ]
    assert lines[4].startswith("- `seed=9`: 3/50 scenes, on AMD EPYC")
    assert f"## {same.name}" in lines and lines[lines.index(f"## {same.name}") + 2].startswith(
        "**Identical**"
    )
    with pytest.raises(UserError, match="holds no job"):
        rerun_markdown(RECORD.parent, tmp_path / "empty")
