"""What an early stop for a still arm would cost (``mtpi.studies.still_stop``), on episodes
whose still steps are known."""

from __future__ import annotations

import json

import pytest

from mtpi.studies.still_stop import still_episodes, stop_table


def test_still_stop_counts_what_each_window_would_cost_and_save(tmp_path):
    """Three recorded episodes: a success that stood still 3 s (not 5) on its way, a failure
    still from step 200 (3 s at 260, 5 s at 300), a failure never still; and one evaluated with
    the stop on, which is left out (its later steps are unknown)."""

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
