"""Seed-aware statistics of closed-loop success: training seeds count as seeds, scenes as scenes.

A cell (a method at a setting) is trained with S seeds and each model evaluated on n scenes.
Pooling the S x n episodes into one Wilson interval treats a repeated scene as a new one and
ignores how much the training seed moves the result, so here:

- ``cell_estimate``: the mean over seeds of the per-seed success rates, with a 95% interval from
  a two-level bootstrap (seeds drawn with replacement, then each drawn seed's scenes drawn with
  replacement). With one seed there is no seed variance to draw from: the estimate is that
  seed's rate and the interval its Wilson interval over scenes (``one_seed`` says so). The
  interval is never narrower than the Wilson interval of all the cell's scenes pooled: outcomes
  that are all equal (0 of 102) give the bootstrap no spread, yet allow a rate of a few percent.
- ``paired_difference``: setting B minus setting A on the same (seed, scene) pairs, the mean over
  seeds of the per-seed differences, with the same two-level bootstrap of the paired
  differences, and whether its interval excludes 0. With no discordant pair at all
  (every scene ended the same under both) the bootstrap has no spread either: the interval is
  then +- the Wilson upper bound of a discordant pair's rate (0 of n).
- ``mcnemar``: the exact McNemar test of one seed's paired scenes (within a seed only).
- ``seed_test``: the seed-level test of a paired difference, where the seed is the unit: the
  two-sided t-test on the per-seed differences (df = seeds - 1) with its t-interval, and the
  exact sign-flip permutation p (never below 2 / 2^seeds: 0.25 with 3 seeds). With few seeds
  the bootstrap's interval is about the range of the seeds' values and says less than it
  seems to; a difference is *established* only where the seed-level test rejects
  (``holm`` adjusts a family of them), else it is "k of n seeds in the same direction".
- ``seed_slopes``: per seed, the least-squares slope of a rate against a log2 count.

Inputs are ``{seed: (n,) 0/1 successes}`` (scene order matters only for pairing). Every
bootstrap is seeded (``rng_seed``), so a table regenerated from a record is the same table.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from scipy import stats as sps
from scipy.stats import binomtest

from mtpi.evaluation.summary import LEVEL, wilson_interval

N_BOOT = 10_000
ALPHA = 0.05  # the seed-level tests' level


@dataclass(frozen=True)
class Estimate:
    """A rate or a difference of rates (fractions) with its 95% interval."""

    value: float
    low: float
    high: float
    seeds: int
    episodes: int  # all episodes (or pairs) behind it

    @property
    def one_seed(self) -> bool:
        """One training seed: the interval is over scenes only (seed variance unknown)."""
        return self.seeds == 1

    @property
    def excludes_zero(self) -> bool:
        """The interval excludes 0 (for a difference: the two settings are told apart)."""
        return self.low > 0 or self.high < 0


def two_level_bootstrap(
    groups: list[np.ndarray], n_boot: int = N_BOOT, rng_seed: int = 0
) -> np.ndarray:
    """(n_boot,) bootstrap draws of the mean over groups of each group's mean: per draw, S groups
    drawn with replacement from the S ``groups`` (seeds), and for each drawn one its values
    (scenes) drawn with replacement, independently per drawn copy."""
    if not groups or any(len(g) == 0 for g in groups):
        raise ValueError("every seed needs at least one scene")
    rng = np.random.default_rng(rng_seed)
    s = len(groups)
    picked = rng.integers(s, size=(n_boot, s))  # which seed fills each slot of each draw
    means = np.empty((n_boot, s))
    for g, values in enumerate(groups):
        values = np.asarray(values, dtype=float)
        slots = picked == g
        draws = rng.integers(len(values), size=(int(slots.sum()), len(values)))
        means[slots] = values[draws].mean(axis=1)
    return means.mean(axis=1)


def _interval(draws: np.ndarray) -> tuple[float, float]:
    tail = (1 - LEVEL) / 2
    lo, hi = np.quantile(draws, [tail, 1 - tail])
    return float(lo), float(hi)


def cell_estimate(by_seed: Mapping, n_boot: int = N_BOOT, rng_seed: int = 0) -> Estimate:
    """A cell's success: ``by_seed`` maps each training seed to its (n,) 0/1 scene outcomes."""
    groups = [np.asarray(v, dtype=float) for v in by_seed.values()]
    if not groups:
        raise ValueError("a cell needs at least one seed's episodes")
    value = float(np.mean([g.mean() for g in groups]))
    episodes = sum(len(g) for g in groups)
    pooled = wilson_interval(int(sum(g.sum() for g in groups)), episodes)
    if len(groups) == 1:
        lo, hi = pooled
    else:
        lo, hi = _interval(two_level_bootstrap(groups, n_boot, rng_seed))
        lo, hi = min(lo, pooled[0]), max(hi, pooled[1])
    return Estimate(value, lo, hi, len(groups), episodes)


def paired_difference(
    base: Mapping, other: Mapping, n_boot: int = N_BOOT, rng_seed: int = 0
) -> Estimate:
    """``other`` minus ``base`` on the same scenes: each maps a seed to (n,) 0/1 outcomes in the
    same scene order; only seeds in both count. One seed: the bootstrap over its scene pairs."""
    seeds = [s for s in base if s in other]
    if not seeds:
        raise ValueError("the two settings share no training seed to pair")
    diffs = []
    for s in seeds:
        a, b = np.asarray(base[s], dtype=float), np.asarray(other[s], dtype=float)
        if a.shape != b.shape:
            raise ValueError(f"seed {s}: {len(a)} scenes against {len(b)}; pair the same scenes")
        diffs.append(b - a)
    value = float(np.mean([d.mean() for d in diffs]))
    pairs = sum(len(d) for d in diffs)
    if not any(d.any() for d in diffs):  # no discordant pair: no spread to bootstrap
        bound = wilson_interval(0, pairs)[1]
        return Estimate(value, -bound, bound, len(seeds), pairs)
    lo, hi = _interval(two_level_bootstrap(diffs, n_boot, rng_seed))
    return Estimate(value, lo, hi, len(seeds), pairs)


def mcnemar(base: np.ndarray, other: np.ndarray) -> tuple[int, int, float]:
    """One seed's paired scenes: (lost, gained, exact two-sided McNemar p)."""
    a, b = np.asarray(base, dtype=bool), np.asarray(other, dtype=bool)
    lost, gained = int((a & ~b).sum()), int((~a & b).sum())
    p = binomtest(lost, lost + gained).pvalue if lost + gained else 1.0
    return lost, gained, float(p)


def format_estimate(e: Estimate, points: bool = False) -> str:
    """``62% [48, 74]`` (a rate) or ``+12 [-4, 28]`` (``points``: a difference), with
    ``, 1 seed`` where the interval is over scenes only."""
    v, lo, hi = 100 * e.value, 100 * e.low, 100 * e.high
    text = f"{v:+.0f} [{lo:+.0f}, {hi:+.0f}]" if points else f"{v:.0f}% [{lo:.0f}, {hi:.0f}]"
    return text + (", 1 seed" if e.one_seed else f", {e.seeds} seeds")


@dataclass(frozen=True)
class SeedTest:
    """A paired difference tested with the seed as the unit (values in the units given)."""

    per_seed: tuple[float, ...]  # each seed's difference, in seed order
    mean: float
    low: float  # the 95% t-interval on the mean (NaN with one seed)
    high: float
    p: float  # two-sided one-sample t-test of the per-seed differences against 0
    sign_flip_p: float  # exact two-sided sign-flip permutation p over the seeds

    @property
    def seeds(self) -> int:
        return len(self.per_seed)

    @property
    def agree(self) -> int:
        """How many seeds lie in the direction of the mean (0 where the mean is 0)."""
        sign = np.sign(self.mean)
        return int(sum(np.sign(d) == sign for d in self.per_seed)) if sign else 0

    def established(self, p: float | None = None) -> bool:
        """The seed-level test rejects at ``ALPHA`` (``p``: an adjusted p, e.g. ``holm``'s)."""
        return (self.p if p is None else p) < ALPHA

    def wording(self, p: float | None = None) -> str:
        """``established`` or ``k of n seeds in the same direction`` (``p``: adjusted)."""
        if self.established(p):
            return "established"
        n = self.seeds
        if n > 1 and not any(self.per_seed):
            return "no seed differs"
        return f"{self.agree} of {n} seed{'s' if n > 1 else ''} in the same direction"


def seed_test(per_seed) -> SeedTest:
    """The seed-level test of per-seed paired differences (a seed's difference: its mean over
    the paired scenes). All equal: p = 1 when they are 0, else 0 (no spread, no doubt left
    about the sign; the t statistic is infinite). One seed: p and the interval are NaN."""
    d = np.asarray(per_seed, dtype=float)
    if d.size == 0:
        raise ValueError("a seed-level test needs at least one seed's difference")
    mean = float(d.mean())
    if d.size == 1:
        return SeedTest(tuple(d.tolist()), mean, np.nan, np.nan, np.nan, 1.0)
    if np.allclose(d, d[0]):
        p, low, high = (1.0 if d[0] == 0 else 0.0), mean, mean
    else:
        test = sps.ttest_1samp(d, 0.0)
        p = float(test.pvalue)
        low, high = (float(x) for x in test.confidence_interval(1 - ALPHA))
    return SeedTest(tuple(d.tolist()), mean, low, high, p, sign_flip_p(d))


def sign_flip_p(per_seed) -> float:
    """Exact two-sided sign-flip permutation p of the mean of ``per_seed`` against 0: the share
    of the 2^n sign patterns whose |mean| is at least the observed one."""
    d = np.asarray(per_seed, dtype=float)
    signs = np.array(np.meshgrid(*[[-1, 1]] * d.size)).reshape(d.size, -1).T
    means = np.abs(signs @ d) / d.size
    return float(np.mean(means >= abs(d.mean()) - 1e-12))


def holm(pvalues) -> np.ndarray:
    """Holm's step-down adjusted p-values of one family (NaN stays NaN, outside the family)."""
    p = np.asarray(pvalues, dtype=float)
    out = np.full(p.shape, np.nan)
    ok = np.flatnonzero(~np.isnan(p))
    order = ok[np.argsort(p[ok], kind="stable")]
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (len(order) - rank) * p[i]))
        out[i] = running
    return out


def seed_slopes(counts, by_seed: Mapping) -> dict:
    """Per seed, the least-squares slope of its rates against log2(``counts``): ``by_seed`` maps
    a seed to its rates, one per count (a seed missing a count is left out)."""
    x = np.log2(np.asarray(counts, dtype=float))
    return {
        s: float(np.polyfit(x, np.asarray(r, dtype=float), 1)[0])
        for s, r in by_seed.items()
        if len(r) == len(x) and not np.isnan(np.asarray(r, dtype=float)).any()
    }


def seed_bootstrap_mean(values, n_boot: int = N_BOOT, rng_seed: int = 0) -> tuple[float, float]:
    """The 95% interval of the mean of per-seed ``values`` from seeds drawn with replacement."""
    v = np.asarray(values, dtype=float)
    rng = np.random.default_rng(rng_seed)
    return _interval(v[rng.integers(v.size, size=(n_boot, v.size))].mean(axis=1))
