"""Seed-aware statistics against cases whose answer is known."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from mtpi.analysis.stats import (
    cell_estimate,
    format_estimate,
    holm,
    mcnemar,
    paired_difference,
    seed_bootstrap_mean,
    seed_slopes,
    seed_test,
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


def test_difference_of_identical_settings_is_zero_with_an_interval_around_it():
    a = {s: outcomes(20 + s, 50, s) for s in range(3)}
    est = paired_difference(a, a)  # no discordant pair: +- the Wilson bound of 0 of 150 pairs
    bound = wilson_interval(0, 150)[1]
    assert (est.value, est.low, est.high) == (0.0, -bound, bound) and not est.excludes_zero
    # the same setting run twice (independent scene outcomes at the same rate): around 0
    b = {s: outcomes(20 + s, 50, 100 + s) for s in range(3)}
    est = paired_difference(a, b)
    assert est.value == 0.0 and est.low < 0 < est.high and not est.excludes_zero


def test_a_difference_every_seed_shows_has_an_interval_above_zero():
    base = {s: outcomes(10, 50, s) for s in range(2)}
    better = {s: np.maximum(base[s], outcomes(30, 50, 10 + s)) for s in range(2)}
    est = paired_difference(base, better)
    assert est.value == pytest.approx(np.mean([(better[s] - base[s]).mean() for s in range(2)]))
    assert est.excludes_zero and est.low > 0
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
    assert two["interval_excludes_0"] and two["change_low"] > 0
    per_seed = [100 * (better[s].mean() - base[s].mean()) for s in range(2)]
    assert two["per_seed"] == pytest.approx(per_seed) and two["agree"] == 2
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


def test_seed_test_on_the_drawer_claims_per_seed_differences():
    """The per-seed differences the heatmap issue quotes (H+R - R and palm - wrist on the
    drawer): sign-flip p 0.25 and 0.19 (8 of 32 and 6 of 32 sign patterns), t-intervals that
    span 0; neither established."""
    hr = seed_test([22, 96, 0, 0, 8])
    palm = seed_test([78, 4, 31, 27, -6])
    assert hr.sign_flip_p == 8 / 32 and palm.sign_flip_p == 6 / 32
    assert hr.low < 0 < hr.high and palm.low < 0 < palm.high
    assert not hr.established() and hr.wording() == "3 of 5 seeds in the same direction"
    assert palm.wording() == "4 of 5 seeds in the same direction"


def test_seed_test_t_interval_by_hand():
    """mean +- t(0.975, df=2) * sd / sqrt(3), t from a table: 4.302653; p from the t statistic
    t = mean / (sd / sqrt 3) = 10 / (5 / sqrt 3) = 3.4641 (df 2): two-sided 0.0742."""
    t = seed_test([5, 10, 15])
    half = 4.302653 * 5 / np.sqrt(3)
    assert (t.low, t.high) == pytest.approx((10 - half, 10 + half), abs=1e-4)
    assert t.p == pytest.approx(0.0742, abs=1e-4) and not t.established()
    assert t.sign_flip_p == 2 / 8  # only all + and all -: the floor with 3 seeds
    strong = seed_test([40, 41, 39])
    assert strong.p < 0.001 and strong.wording() == "established"
    assert seed_test([0, 0, 0]).p == 1.0 and seed_test([3, 3, 3]).p == 0.0
    assert (
        np.isnan(seed_test([7]).p)
        and seed_test([7]).wording() == "1 of 1 seed in the same direction"
    )


def test_holm_adjusts_in_step_down_order():
    """Holm (1979) on 0.01, 0.04, 0.03 (3 tests): 0.03, min-monotone 0.06, 0.06."""
    assert holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    adjusted = holm([0.2, np.nan, 0.001])
    assert adjusted[2] == pytest.approx(0.002) and adjusted[0] == pytest.approx(0.2)
    assert np.isnan(adjusted[1])


def test_seed_slopes_are_points_per_doubling():
    """Rates 10, 20, 30 at 25, 50, 100 demos rise 10 points per doubling of the count."""
    slopes = seed_slopes([25, 50, 100], {0: [10, 20, 30], 1: [5, 5, 5], 2: [1, np.nan, 2]})
    assert slopes == pytest.approx({0: 10.0, 1: 0.0})
    lo, hi = seed_bootstrap_mean([10.0, 0.0])
    assert (lo, hi) == (0.0, 10.0)
