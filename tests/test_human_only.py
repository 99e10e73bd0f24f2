"""The drawer's claims (``mtpi.analysis.human_only``) on synthetic jobs whose per-seed rates on
each direction are known exactly."""

import numpy as np
import pandas as pd
import pytest

from mtpi.analysis.human_only import (
    direction_rates,
    goal_table,
    human_demos_by_direction,
    human_only_claims,
    human_only_markdown,
    references,
    with_settings,
)
from mtpi.analysis.stats import cell_estimate, format_estimate, holm

N = 20  # scenes per direction per job
STYLE = "style@collect.human.embodiment.style"
KEYS = ["experiment", "data.human_demos", STYLE]


def job(method, human, style, seed, left, right=N):
    """Episode rows of one job: the first ``left`` of its N left scenes succeed, and ``right``
    of its N right ones."""
    rows = []
    for direction, k in (("left", left), ("right", right)):
        rows += [
            {"method": method, "data.human_demos": human, STYLE: style, "seed": seed,
             "direction": direction, "episode": i + (N if direction == "right" else 0),
             "successes": float(i < k), "status": "ok", "job": f"{method}{human}{style}{seed}"}
            for i in range(N)
        ]  # fmt: skip
    return rows


MATCHED = "MT-π (H+R, 100 human, style matched)"
LEFT = {  # setting -> left successes per seed (of N)
    (("MT-π", 100, "matched")): [18, 20, 16, 19, 17],
    (("MT-π", 100, "natural")): [2, 0, 4],
    (("MT-π", 0, None)): [0, 0, 0, 1, 0],
    (("DP", 0, None)): [0, 2, 0],
    (("ACT", 0, None)): [1, 0, 0],
}


@pytest.fixture
def episodes():
    rows = [
        r
        for (method, human, style), left in LEFT.items()
        for seed, k in enumerate(left)
        for r in job(method, human, style, seed, k)
    ]
    return pd.DataFrame(rows)


def test_per_seed_rates_by_direction(episodes):
    rates = direction_rates(with_settings(episodes, KEYS))
    assert rates.loc[(MATCHED, "left")].tolist() == [90, 100, 80, 95, 85]
    assert rates.loc[("DP", "left")].dropna().tolist() == [0, 10, 0]
    right = rates.xs("right", level="direction").to_numpy()
    assert (right[~np.isnan(right)] == 100).all() and np.isnan(
        right
    ).sum() == 6  # 3 settings of 3 seeds


def test_the_reference_minus_each_setting_on_the_human_only_direction_with_holm(episodes):
    ok = with_settings(episodes, KEYS)
    assert references(ok) == [MATCHED]
    claims = human_only_claims(ok, MATCHED).set_index("against")
    assert set(claims.index) == {"ACT", "DP", "MT-π (R)", "MT-π (H+R, 100 human, style natural)"}
    # paired on the seeds both have: DP has seeds 0-2, so 90-0, 100-10, 80-0
    assert claims.loc["DP", "per_seed"] == (90, 90, 80) and claims.loc["DP", "seeds"] == 3
    assert claims.loc["MT-π (R)", "per_seed"] == (90, 100, 80, 90, 85)
    assert claims.loc["MT-π (R)", "mean"] == pytest.approx(89)
    np.testing.assert_allclose(claims["p_holm"], holm(claims["p"].to_numpy()))
    assert claims.loc["MT-π (R)", "verdict"] == "established"
    assert claims.loc["MT-π (R)", "sign_flip_p"] == pytest.approx(2 / 32)


def test_the_page_sections_need_both_directions_and_a_matched_reference(episodes):
    lines = human_only_markdown(episodes, KEYS)
    assert any(line.startswith("### Pushing left") and MATCHED in line for line in lines)
    assert sum(line.startswith("| ") and "established" in line for line in lines) >= 1
    assert human_only_markdown(episodes[episodes["direction"] == "left"], KEYS) == []
    natural_only = episodes[episodes[STYLE] != "matched"]
    assert human_only_markdown(natural_only, KEYS) == []


def test_each_seeds_human_demos_pushing_left_are_tabulated_per_setting(episodes):
    left_demos = [47, 55, 50, 54, 53]  # of 100, per seed (the drawer's collection seeds 0-4)
    human = episodes["data.human_demos"] > 0
    seed = episodes["seed"]
    episodes.loc[human, "human_direction_left"] = seed[human].map(dict(enumerate(left_demos)))
    episodes.loc[human, "human_direction_right"] = 100 - episodes.loc[human, "human_direction_left"]
    demos = human_demos_by_direction(with_settings(episodes, KEYS))
    assert demos.loc[MATCHED].tolist() == ["47/100", "55/100", "50/100", "54/100", "53/100"]
    natural = "MT-π (H+R, 100 human, style natural)"
    assert demos.loc[natural].tolist() == ["47/100", "55/100", "50/100", "-", "-"]  # seeds 0-2
    assert "MT-π (R)" not in demos.index  # no human demos
    lines = human_only_markdown(episodes, KEYS)
    assert f"| {MATCHED} | 47/100 | 55/100 | 50/100 | 54/100 | 53/100 |" in lines
    assert human_demos_by_direction(
        with_settings(episodes.drop(columns=["human_direction_left"]), KEYS)
    ).empty


def test_each_setting_on_the_human_only_direction_against_the_papers_figure(episodes):
    goals = goal_table(with_settings(episodes, KEYS)).set_index("setting")
    assert goals.loc[MATCHED, "goal"] == ">= 80%" and goals.loc["DP", "goal"] == "<= 10%"
    # the matched rates 90, 100, 80, 95, 85: mean 90, every seed at 80 or more
    outcomes = {s: np.arange(N) < k for s, k in enumerate(LEFT[("MT-π", 100, "matched")])}
    assert goals.loc[MATCHED, "success [95% CI]"] == format_estimate(cell_estimate(outcomes))
    assert goals.loc[MATCHED, ["mean meets it", "seeds meeting it"]].tolist() == ["yes", "5 of 5"]
    # the natural hand's 10, 0, 20: mean 10 meets the ceiling, its third seed does not
    natural = "MT-π (H+R, 100 human, style natural)"
    assert goals.loc[natural, ["mean meets it", "seeds meeting it"]].tolist() == ["yes", "2 of 3"]
    weaker = episodes.copy()  # the matched seed 2 solving 8 of 20: 40%, the mean 82
    rows = (weaker["job"] == "MT-π100matched2") & (weaker["direction"] == "left")
    weaker.loc[rows, "successes"] = (weaker.loc[rows, "episode"] < 8).astype(float)
    dp_rows = (weaker["job"].str.startswith("DP")) & (weaker["direction"] == "left")
    weaker.loc[dp_rows, "successes"] = 1.0  # DP solves every left scene: 100%
    goals = goal_table(with_settings(weaker, KEYS)).set_index("setting")
    assert goals.loc[MATCHED, ["mean meets it", "seeds meeting it"]].tolist() == ["yes", "4 of 5"]
    assert goals.loc["DP", ["mean meets it", "seeds meeting it"]].tolist() == ["no", "0 of 3"]
    assert "### Pushing left against the paper's figure" in human_only_markdown(weaker, KEYS)
