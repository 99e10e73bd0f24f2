"""Sweep tables: episodes grouped by config-group choices (also defaults nobody overrode), the
95% Wilson interval against its textbook values, training metrics per cell."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from mtpi.analysis.results import load_episodes, load_runs, main, wilson_interval
from mtpi.analysis.sweep import paired_change


def test_wilson_interval_matches_the_formula():
    lo, hi = wilson_interval(47, 50)  # p = 0.94, z = 1.96: (0.8378, 0.9794)
    assert lo == pytest.approx(0.8378, abs=5e-4) and hi == pytest.approx(0.9794, abs=5e-4)
    assert wilson_interval(0, 20)[0] == 0.0 and wilson_interval(0, 20)[1] == pytest.approx(
        0.1611, abs=5e-4
    )


def write_run(
    root: Path, name: str, loss: str, overrides: list[str], successes: list[bool], px: float
):
    run = root / name
    (run / "eval").mkdir(parents=True)
    (run / "train").mkdir()
    choices = {"loss": loss, "retarget": "on"}
    episodes = [
        {"index": i, "seed": i, "success": s, "length_steps": 10} for i, s in enumerate(successes)
    ]
    eval_res = {
        "status": "ok",
        "overrides": overrides,
        "choices": choices,
        "metrics": {"episodes": episodes},
    }
    (run / "eval" / "results.json").write_text(json.dumps(eval_res))
    train_res = {
        "status": "ok",
        "overrides": overrides,
        "choices": choices,
        "metrics": {"val/robot/track_px": px},
        "diagnostics": {"domain_probe_init": 1.0, "alarms": []},
    }
    (run / "train" / "results.json").write_text(json.dumps(train_res))
    outer = {
        "status": "ok",
        "overrides": overrides,
        "choices": choices,
        "metrics": {"success_rate": 0.5, "val/robot/track_px": px},
    }
    (run / "results.json").write_text(json.dumps(outer))


def test_tables_group_by_choices_and_count_each_run_once(tmp_path, capsys):
    write_run(tmp_path, "0", "diffusion", [], [True] * 9 + [False], 1.5)  # the default loss
    write_run(tmp_path, "1", "kl", ["loss=kl"], [True] * 5 + [False] * 5, 2.5)
    eps = load_episodes(tmp_path)
    assert sorted(eps.groupby("loss").size().items()) == [("diffusion", 10), ("kl", 10)]
    runs = load_runs(tmp_path)
    assert len(runs) == 2  # the training results, not also the mtpi.run summary around them
    main([str(tmp_path), "--rows", "loss", "--cols", "retarget", "--metrics", "val/robot/track_px"])
    out = capsys.readouterr().out
    assert "90% [60, 98] (9/10)" in out and "50% [24, 76] (5/10)" in out
    assert "1.5" in out and "2.5" in out


def test_paired_change_counts_the_scenes_a_setting_lost_and_gained():
    """The same 50 scenes: 15 successes, 11 of them lost and 1 scene gained under appearance
    by model a (exact McNemar p = P(X <= 1 or X >= 11 | 12, 1/2) = 26 / 4096), nothing changed
    for model b: -20 and 0 points, -10 the mean over models; a p-value only within one model."""
    import pandas as pd

    base = [i < 15 for i in range(50)]
    moved = [(i < 15 and i >= 11) or i == 20 for i in range(50)]
    rows = [
        {"method": "MT-π", "checkpoint": "a", "perturb": p, "episode": i, "successes": int(s),
         "status": "ok"}
        for p, successes in (("none", base), ("appearance", moved)) for i, s in enumerate(successes)
    ]  # fmt: skip
    rows += [{**r, "checkpoint": "b", "successes": 1} for r in rows]  # a second model, no change
    rows += [{"method": "MT-π", "checkpoint": "c", "perturb": "none", "episode": 0,
              "successes": 0, "status": "failed"}]  # fmt: skip
    table = paired_change(pd.DataFrame(rows), "perturb", "none").set_index("perturb")
    row = table.loc["appearance"]
    assert (row["pairs"], row["lost"], row["gained"]) == (100, 11, 1)
    assert row["change"] == pytest.approx(-10.0) and row["seeds"] == 2
    assert row["change_low"] < -10 < row["change_high"] and pd.isna(row["p"])
    one = paired_change(pd.DataFrame(rows[:100]), "perturb", "none").iloc[0]
    assert (one["lost"], one["gained"], one["change"]) == (11, 1, pytest.approx(-20.0))
    assert one["p"] == pytest.approx(26 / 4096) and one["separated"]


def test_still_stop_counts_what_each_window_would_cost_and_save(tmp_path):
    """Three recorded episodes: a success that stood still 3 s (not 5) on its way, a failure
    still from step 200 (3 s at 260, 5 s at 300), a failure never still; and one evaluated with
    the stop on, which is left out (its later steps are unknown)."""
    from mtpi.analysis.still_stop import still_episodes, stop_table

    def ep(success, length, still3, still5, stopped=False):
        first = {"3": still3, "5": still5, "8": None, "12": None}
        return {
            "success": success,
            "length_steps": length,
            "first_still_step": first,
            "stopped_stuck": stopped,
        }

    episodes = [ep(True, 150, 100, None), ep(False, 600, 260, 300), ep(False, 600, None, None)]
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "results.json").write_text(json.dumps({"metrics": {"episodes": episodes}}))
    (tmp_path / "b").mkdir()
    stopped = {"metrics": {"episodes": [ep(False, 260, 260, None, stopped=True)]}}
    (tmp_path / "b" / "results.json").write_text(json.dumps(stopped))
    table = stop_table(still_episodes([tmp_path])).set_index("window_s")
    assert table.loc[3, "successes_lost"] == 1 and table.loc[5, "successes_lost"] == 0
    assert table.loc[3, "failures_ended"] == table.loc[5, "failures_ended"] == 1
    assert table.loc[3, "steps_saved"] == pytest.approx((600 - 260) / 1350)
    assert table.loc[5, "steps_saved"] == pytest.approx((600 - 300) / 1350)
    assert table.loc[8, "failures_ended"] == 0 and table.loc[8, "successes"] == 1
