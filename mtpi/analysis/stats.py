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
  differences; ``separated`` only when the interval excludes 0. With no discordant pair at all
  (every scene ended the same under both) the bootstrap has no spread either: the interval is
  then +- the Wilson upper bound of a discordant pair's rate (0 of n).
- ``mcnemar``: the exact McNemar test of one seed's paired scenes (within a seed only).

Inputs are ``{seed: (n,) 0/1 successes}`` (scene order matters only for pairing). Every
bootstrap is seeded (``rng_seed``), so a table regenerated from a record is the same table.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from scipy.stats import binomtest

from mtpi.evaluation.summary import LEVEL, wilson_interval

N_BOOT = 10_000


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
    def separated(self) -> bool:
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
