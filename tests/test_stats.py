"""Seed-aware statistics against cases whose answer is known."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from mtpi.analysis.stats import (
    cell_estimate,
    format_estimate,
    mcnemar,
    paired_difference,
    two_level_bootstrap,
    wilson_interval,
)
from mtpi.analysis.sweep import cell_summary, paired_change


def outcomes(k: int, n: int, rng_seed: int = 0) -> np.ndarray:
    x = np.r_[np.ones(k), np.zeros(n - k)]
    np.random.default_rng(rng_seed).shuffle(x)
    return x


def test_one_seed_is_the_wilson_interval_of_its_scenes():
    est = cell_estimate({0: outcomes(39, 50)})
    assert est.value == pytest.approx(0.78)
    assert (est.low, est.high) == pytest.approx(wilson_interval(39, 50))
    assert est.one_seed and est.seeds == 1 and est.episodes == 50
    assert format_estimate(est) == "78% [65, 87], 1 seed"


def test_two_seeds_that_disagree_entirely_span_the_seed_draws():
    """Seed 0 succeeds everywhere, seed 1 nowhere: scenes resample to the same rate, so the
    draws are the seed draws alone, by hand: 1.0 (1/4), 0.5 (1/2), 0.0 (1/4). The interval is
    [0, 1]; pooling the 100 episodes would claim 50% [40, 60]."""
    groups = [np.ones(50), np.zeros(50)]
    draws = two_level_bootstrap(groups, n_boot=20_000)
    assert set(np.unique(draws)) == {0.0, 0.5, 1.0}
    freq = {v: np.mean(draws == v) for v in (0.0, 0.5, 1.0)}
    assert freq == pytest.approx({0.0: 0.25, 0.5: 0.5, 1.0: 0.25}, abs=0.015)
    est = cell_estimate({0: groups[0], 1: groups[1]})
    assert (est.value, est.low, est.high) == (0.5, 0.0, 1.0)
    assert wilson_interval(50, 100)[1] - wilson_interval(50, 100)[0] < 0.2


def test_seeds_that_agree_give_an_interval_like_the_pooled_scenes():
    """Three seeds with the same rate: the seed level adds little, the scene level gives about
    the binomial spread of 150 episodes (sd sqrt(.6 .4 / 150) = 0.04)."""
    est = cell_estimate({s: outcomes(30, 50, s) for s in range(3)})
    assert est.value == pytest.approx(0.6)
    assert est.high - est.low == pytest.approx(2 * 1.96 * np.sqrt(0.24 / 150), rel=0.2)


def test_seeds_that_all_fail_keep_the_wilson_interval_of_their_scenes():
    """0 of 102 over two seeds: the bootstrap has no spread, the pooled scenes still allow a
    few percent."""
    est = cell_estimate({0: np.zeros(51), 1: np.zeros(51)})
    assert (est.value, est.low) == (0.0, 0.0)
    assert est.high == pytest.approx(wilson_interval(0, 102)[1]) and est.high > 0.03


def test_difference_of_identical_settings_is_zero_and_not_separated():
    a = {s: outcomes(20 + s, 50, s) for s in range(3)}
    est = paired_difference(a, a)  # no discordant pair: +- the Wilson bound of 0 of 150 pairs
    bound = wilson_interval(0, 150)[1]
    assert (est.value, est.low, est.high) == (0.0, -bound, bound) and not est.separated
    # the same setting run twice (independent scene outcomes at the same rate): around 0
    b = {s: outcomes(20 + s, 50, 100 + s) for s in range(3)}
    est = paired_difference(a, b)
    assert est.value == 0.0 and est.low < 0 < est.high and not est.separated


def test_a_difference_every_seed_shows_is_separated():
    base = {s: outcomes(10, 50, s) for s in range(2)}
    better = {s: np.maximum(base[s], outcomes(30, 50, 10 + s)) for s in range(2)}
    est = paired_difference(base, better)
    assert est.value == pytest.approx(np.mean([(better[s] - base[s]).mean() for s in range(2)]))
    assert est.separated and est.low > 0
    assert format_estimate(est, points=True).endswith(", 2 seeds")


def test_pairing_needs_the_same_scenes():
    with pytest.raises(ValueError, match="pair the same scenes"):
        paired_difference({0: np.ones(5)}, {0: np.ones(4)})
    with pytest.raises(ValueError, match="share no training seed"):
        paired_difference({0: np.ones(5)}, {1: np.ones(5)})


def test_mcnemar_counts_discordant_pairs():
    a = np.array([1, 1, 1, 0, 0, 0, 1, 0], bool)
    b = np.array([1, 0, 0, 1, 1, 1, 1, 1], bool)
    lost, gained, p = mcnemar(a, b)
    assert (lost, gained) == (2, 4)
    assert p == pytest.approx(0.6875)  # two-sided binomial, 2 of 6 at 1/2: 2 * 22 / 64


def _episodes(rates: dict) -> pd.DataFrame:
    """Episode rows of finished jobs: {(setting, seed): 0/1 array}."""
    return pd.DataFrame(
        [
            {
                "method": "MT-π",
                "knob": k,
                "seed": s,
                "episode": i,
                "status": "ok",
                "successes": int(v),
                "episodes": 1,
            }
            for (k, s), arr in rates.items()
            for i, v in enumerate(arr)
        ]
    )


def test_cell_summary_is_the_mean_over_seeds_with_the_bootstrap_interval():
    arr = {("a", 0): np.ones(40), ("a", 1): np.zeros(40), ("b", 0): outcomes(30, 40)}
    cells = cell_summary(_episodes(arr), ["method", "knob"]).set_index("knob")
    assert cells.loc["a", ["success_rate", "ci_low", "ci_high", "seeds"]].tolist() == [
        0.5,
        0.0,
        1.0,
        2,
    ]
    assert (cells.loc["b", "ci_low"], cells.loc["b", "ci_high"]) == pytest.approx(
        wilson_interval(30, 40)
    )
    assert cells.loc["b", "seeds"] == 1 and np.isnan(cells.loc["b", "seed_std"])


def test_paired_change_gives_mcnemar_only_within_one_seed():
    base = {s: outcomes(10, 50, s) for s in range(2)}
    better = {s: np.maximum(base[s], outcomes(30, 50, 10 + s)) for s in range(2)}
    rows = {("base", s): base[s] for s in range(2)} | {("new", s): better[s] for s in range(2)}
    two = paired_change(_episodes(rows), "knob", "base").iloc[0]
    assert two["seeds"] == 2 and two["pairs"] == 100 and np.isnan(two["p"])
    assert two["separated"] and two["change_low"] > 0
    one = paired_change(_episodes({k: v for k, v in rows.items() if k[1] == 0}), "knob", "base")
    lost, gained, p = mcnemar(base[0], better[0])
    assert one.iloc[0][["lost", "gained", "p"]].tolist() == [lost, gained, pytest.approx(p)]


def test_human_video_gain_pairs_each_style_of_human_demos_with_the_methods_without():
    """A key only the H+R jobs set (the demonstrator's style) names an H+R setting: each style
    is paired with MT-π (R), whose jobs do not set it, scene by scene."""
    from mtpi.analysis.sweep import human_video_gain

    style = "style@collect.human.embodiment.style"
    r, matched = outcomes(10, 40, 1), outcomes(30, 40, 2)
    natural = r.copy()  # the same scenes solved as without human video: a change of 0
    jobs = [
        ("MT-π", 0, None, r),
        ("MT-π", 100, "matched", matched),
        ("MT-π", 100, "natural", natural),
    ]
    rows = [
        {"status": "ok", "method": m, "data.human_demos": h, style: st, "seed": 0, "episode": i,
         "successes": int(v), "episodes": 1}
        for m, h, st, arr in jobs
        for i, v in enumerate(arr)
    ]  # fmt: skip
    gain = human_video_gain(pd.DataFrame(rows), ["data.human_demos", style]).set_index("H+R")
    assert set(gain["against"]) == {"MT-π (R)"} and gain["pairs"].tolist() == [40, 40]
    m = gain.loc["MT-π (H+R, 100 human, style matched)"]
    assert m["change"] == pytest.approx(100 * (matched.mean() - r.mean()))
    assert gain.loc["MT-π (H+R, 100 human, style natural)", "change"] == 0
