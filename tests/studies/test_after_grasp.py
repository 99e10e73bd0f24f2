"""What happens after the grasp (``mtpi.studies.after_grasp``): counts and medians on episodes
whose facts are known, and the committed heatmap table is what its record generates."""

from __future__ import annotations

import shlex
from pathlib import Path

import pandas as pd
import pytest

from mtpi.studies.after_grasp import after_grasp_table, main

REPO = Path(__file__).resolve().parents[2]
TABLE = REPO / "analysis" / "results" / "heatmap_after_grasp" / "table.md"


def test_grasps_tilts_and_goal_distances_per_cell():
    """DP: one upright success, a grasp that tilted 40° and ended 20 cm from the plate, one
    never grasped; MT-π: two upright successes and an upright grasp that failed 5 cm off."""
    rows = [
        ("DP", 1, "success", 1.0, 0.5),
        ("DP", 0, "dropped", 40.0, 20.0),
        ("DP", 0, "never_grasped", 60.0, 30.0),
        ("MT-π", 1, "success", 2.0, 0.4),
        ("MT-π", 1, "success", 4.0, 0.6),
        ("MT-π", 0, "placed_off_plate", 8.0, 5.0),
    ]
    episodes = pd.DataFrame(
        rows, columns=["method", "success_rate", "outcome", "max_tilt_deg", "item_to_plate_cm"]
    )
    table = after_grasp_table(episodes, ["method"]).set_index("method")
    assert table.loc["DP", "scenes"] == 3 and table.loc["DP", "grasped"] == 2
    assert table.loc["DP", "success of grasped"] == "1/2"
    assert table.loc["DP", "grasped, tilted > 30°"] == 1  # the never-grasped 60° is not counted
    assert table.loc["DP", "success of grasped within 10°"] == "1/1"
    assert table.loc["DP", "median tilt °, failed grasps"] == 40.0
    assert table.loc["DP", "median item_to_plate_cm, failed grasps"] == 20.0
    assert table.loc["MT-π", "median tilt °, successes"] == 3.0
    assert table.loc["MT-π", "success of grasped within 10°"] == "2/3"
    assert table.loc["MT-π", "grasped, tilted > 30°"] == 0


def test_the_committed_table_is_what_its_record_generates(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)  # the header names the record relative to the repository
    header, *body = TABLE.read_text().splitlines()
    argv = shlex.split(header.split("mtpi.studies.after_grasp ")[1].split("; do not edit")[0])
    out = argv.index("--out")
    argv[out + 1] = str(tmp_path)
    main(argv)
    assert (tmp_path / "table.md").read_text().splitlines()[1:] == body


def test_bad_input_is_one_line_and_exit_code_2(capsys, tmp_path):
    record = REPO / "analysis" / "results" / "heatmap_mini"
    for argv in (["--by", "nope"], ["--where", "data.robot_demos=7"]):
        with pytest.raises(SystemExit) as stop:
            main([str(record), *argv, "--out", str(tmp_path / "t")])
        assert stop.value.code == 2
        err = capsys.readouterr().err
        assert err.startswith("error: ") and err.count("\n") == 1
    assert not (tmp_path / "t").exists()
