"""The heatmap's claims on a synthetic grid whose per-seed rates are known exactly."""

import numpy as np
import pandas as pd
import pytest

from mtpi.analysis.figures import HUMAN, ROBOT
from mtpi.analysis.scaling import (
    baseline_match,
    doubling_gain,
    fewer_robot_demos,
    human_gain,
    per_seed_rates,
    scaling_markdown,
    trends,
)

N = 50  # scenes per job


def job(method, robot, human, seed, successes, status="ok"):
    """Episode rows of one job: the first ``successes`` of its N scenes succeed."""
    return [
        {"method": method, ROBOT: robot, HUMAN: human, "seed": seed, "episode": i,
         "successes": float(i < successes), "status": status, "job": f"{method}{robot}{human}{seed}"}
        for i in range(N)
    ]  # fmt: skip


def grid(rate) -> pd.DataFrame:
    """MT-π at robot {5, 10} x human {0, 25, 50, 100}, DP and ACT at human 0; ``rate(method,
    robot, human, seed)`` gives each job's successes of N."""
    rows = []
    for seed in range(3):
        for r in (5, 10):
            for h in (0, 25, 50, 100):
                rows += job("MT-π", r, h, seed, rate("MT-π", r, h, seed))
            for m in ("DP", "ACT"):
                rows += job(m, r, 0, seed, rate(m, r, 0, seed))
    return pd.DataFrame(rows)


def linear(method, r, h, seed):
    """MT-π: 5 + 5 per doubling above 25 human demos + a big jump with any human video; seeds
    shift everything by 0 / 1 / 2 scenes; DP = MT-π (R) + one scene at seed 1; ACT far below."""
    base = 5 + seed
    if method == "MT-π":
        return base + (20 + 5 * int(np.log2(h / 25)) if h else 0)
    return base + (seed == 1) if method == "DP" else 0


def test_per_seed_rates_are_points_of_each_job():
    rates = per_seed_rates(grid(linear))
    assert rates.loc[("MT-π", 5, 100)].tolist() == [100 * (5 + s + 30) / N for s in range(3)]


def test_human_gain_is_established_where_every_seed_agrees():
    gain = human_gain(grid(linear)).set_index([ROBOT, HUMAN])
    # the same +40 / +50 / +60 points in every seed: zero spread, established after Holm
    assert gain.loc[(5, 25), "per_seed"] == pytest.approx((40.0, 40.0, 40.0))
    assert gain.loc[(10, 100), "mean"] == pytest.approx(60.0)
    assert len(gain) == 6 and (gain["verdict"] == "established").all()


def test_noisy_gain_is_not_established_and_says_how_many_seeds_agree():
    def noisy(method, r, h, seed):
        return linear(method, r, h, seed) + (h > 0) * (-21, 0, 15)[seed]

    gain = human_gain(grid(noisy)).set_index([ROBOT, HUMAN])
    assert gain.loc[(5, 25), "per_seed"] == pytest.approx((-2.0, 40.0, 70.0))
    assert gain.loc[(5, 25), "verdict"] == "2 of 3 seeds in the same direction"
    assert (gain["p_holm"] >= gain["p"]).all()


def test_doubling_gain_is_ten_points_per_doubling():
    doubling = doubling_gain(grid(linear)).set_index(ROBOT)
    assert doubling.loc[5, "mean"] == pytest.approx(10.0)  # 5 scenes of 50 per doubling
    assert doubling.loc[5, "per_seed"] == pytest.approx((10.0, 10.0, 10.0))
    assert doubling.loc[5, "verdict"] == "established"


def test_baseline_match_reads_matches_differs_undetermined():
    match = baseline_match(grid(linear)).set_index(["against", ROBOT])
    # MT-π (R) - DP: 0, -2, 0 points: t-interval holds 0 and lies in +-15
    assert match.loc[("DP", 5), "per_seed"] == pytest.approx((0.0, -2.0, 0.0))
    assert match.loc[("DP", 5), "match"] == "matches"
    # MT-π (R) - ACT: +10, +12, +14 points in every seed: differs after Holm
    assert match.loc[("ACT", 5), "match"] == "differs"

    def spread(method, r, h, seed):
        return linear(method, r, h, seed) + (method == "DP") * (0, 20, -15)[seed]

    wide = baseline_match(grid(spread)).set_index(["against", ROBOT])
    assert wide.loc[("DP", 5), "match"] == "undetermined"


def test_fewer_robot_demos_finds_the_smallest_count_that_reaches():
    def baseline_strong(method, r, h, seed):
        return 40 + seed if method == "DP" and r == 10 else linear(method, r, h, seed)

    fewer = fewer_robot_demos(grid(baseline_strong)).set_index(["against", "baseline robot"])
    row = fewer.loc[("DP", 10)]
    # MT-π (100 human, 5 robot) has 35 + s of 50, DP (10 robot) 40 + s: -10 points in every
    # seed, inside the 15-point margin: reaches, at half the robot demos
    assert row["per_seed"] == pytest.approx((-10.0, -10.0, -10.0))
    assert bool(row["reaches"]) and row["smallest"] == 5 and bool(row["forty_percent"])


def test_trends_slopes_along_each_count():
    trend = trends(grid(linear)).set_index(["along", "at"])
    assert trend.loc[(HUMAN, f"{ROBOT} = 5"), "mean"] == pytest.approx(10.0)
    assert trend.loc[(ROBOT, f"{HUMAN} = 0"), "mean"] == pytest.approx(0.0)


def test_a_failed_job_drops_its_seed_from_the_comparisons():
    episodes = grid(linear)
    failed = (episodes["method"] == "MT-π") & (episodes[HUMAN] == 25) & (episodes["seed"] == 2)
    episodes.loc[failed, "status"] = "failed"
    gain = human_gain(episodes).set_index([ROBOT, HUMAN])
    assert gain.loc[(5, 25), "seeds"] == 2 and gain.loc[(5, 50), "seeds"] == 3


def test_the_page_sections_name_every_claim():
    text = "\n".join(scaling_markdown(grid(linear)))
    for heading in ("(S2) Human video", "gain per doubling", "(S4)", "(40%)", "Trends"):
        assert heading in text
