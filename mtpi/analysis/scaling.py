"""The data-scaling heatmap's claims, decided with the seed as the unit
(docs/results/protocols/heatmap.md): from a sweep's episode rows (``load_sweep(...,
episodes=True)``) of MT-π over robot x human demo counts and DP / ACT at human = 0.

- ``per_seed_rates``: a table of each (method, robot, human) cell's success per seed (points).
- ``human_gain``: (S2) MT-π (human h) - MT-π (human 0) at the given robot counts, Holm over
  the family; ``doubling_gain``: points per doubling of human demos (per-seed slopes).
- ``baseline_match``: (S4) MT-π (R) - DP / ACT at each robot count: *matches* where the
  t-interval contains 0 and lies inside +-``margin``; *differs* where Holm's p < 0.05.
- ``fewer_robot_demos``: (40%) per baseline and robot count r', the smallest r < r' at which
  MT-π (human ``human``, robot r) is non-inferior to the baseline at r' by ``margin`` points.
- ``trends``: per robot count, the mean per-seed slope against log2(human demos) (h > 0), and
  per human count against log2(robot demos), with seed-bootstrap intervals (descriptive).

A comparison pairs two cells on the seeds both have, each seed's difference its mean over
the same scenes (the seed draws the same robot demos in both: ``data.windows.split_demos``).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from mtpi.analysis.claims import (
    decide,
    flip_cell,
    interval_cell,
    p_cell,
    paired_seeds,
    per_seed_grid,
    points_cell,
    seeds_cell,
    table_lines,
)
from mtpi.analysis.figures import HUMAN, ROBOT
from mtpi.analysis.stats import seed_bootstrap_mean, seed_slopes, seed_test

MT = "MT-π"
BASELINES = ("DP", "ACT")
MARGIN = 15.0  # points: "matches" / "non-inferior" within this (the protocol's)


def per_seed_rates(episodes: pd.DataFrame) -> pd.DataFrame:
    """(method, robot, human) rows, one column per seed: success in points over its scenes."""
    ok = episodes[episodes["status"] == "ok"]
    return 100 * ok.groupby(["method", ROBOT, HUMAN, "seed"])["successes"].mean().unstack("seed")


def _outcomes(episodes: pd.DataFrame, method: str, robot: int, human: int) -> pd.DataFrame:
    """(episode) x seed table of 0/1 successes of one cell (empty where it did not run)."""
    ok = episodes[episodes["status"] == "ok"]
    cell = ok[(ok["method"] == method) & (ok[ROBOT] == robot) & (ok[HUMAN] == human)]
    return cell.pivot_table(index="episode", columns="seed", values="successes", aggfunc="first")


def compare(episodes: pd.DataFrame, a: tuple, b: tuple) -> dict | None:
    """Cell ``a`` minus cell ``b`` (each ``(method, robot, human)``), paired by seed and scene:
    the seed-level test's fields, or None where they share no seed."""
    return paired_seeds(_outcomes(episodes, *a), _outcomes(episodes, *b))


def human_gain(episodes: pd.DataFrame, robots=(5, 10)) -> pd.DataFrame:
    """(S2) per robot count in ``robots`` and human count h > 0: MT-π (r, h) - MT-π (r, 0)."""
    ok = episodes[(episodes["status"] == "ok") & (episodes["method"] == MT)]
    rows = []
    for r in robots:
        for h in sorted(ok.loc[(ok[ROBOT] == r) & (ok[HUMAN] > 0), HUMAN].unique()):
            c = compare(episodes, (MT, r, int(h)), (MT, r, 0))
            if c:
                rows.append({ROBOT: r, HUMAN: int(h), **c})
    return decide(rows)


def _positive_count_slopes(cell: pd.DataFrame) -> tuple[list, dict]:
    """A (count x seed) table of rates: its counts > 0 and, where there are two or more, each
    seed's slope against log2 of them (``stats.seed_slopes``; else no slopes)."""
    counts = [c for c in cell.index if c > 0]
    if len(counts) < 2:
        return counts, {}
    return counts, seed_slopes(counts, {s: cell.loc[counts, s].to_numpy() for s in cell.columns})


def doubling_gain(episodes: pd.DataFrame, robots=(5, 10)) -> pd.DataFrame:
    """(S2) per robot count: points per doubling of human demos over h > 0 (per-seed slopes),
    mean with its t-interval and seed-bootstrap interval; Holm over the robot counts."""
    rates = per_seed_rates(episodes)
    rows = []
    for r in robots:
        if (MT, r) not in rates.index.droplevel(HUMAN):
            continue
        counts, slopes = _positive_count_slopes(rates.loc[(MT, r)])
        if not slopes:
            continue
        t = seed_test(list(slopes.values()))
        lo, hi = seed_bootstrap_mean(list(slopes.values()))
        rows.append(
            {
                ROBOT: r,
                "human counts": ", ".join(str(int(h)) for h in counts),
                "seeds": len(slopes),
                "per_seed": t.per_seed,
                "mean": t.mean,
                "t_low": t.low,
                "t_high": t.high,
                "boot_low": lo,
                "boot_high": hi,
                "p": t.p,
                "sign_flip_p": t.sign_flip_p,
                "agree": t.agree,
                "test": t,
            }
        )
    return decide(rows)


def baseline_match(episodes: pd.DataFrame, margin: float = MARGIN) -> pd.DataFrame:
    """(S4) at each robot count: MT-π (R) - DP and - ACT; ``match``: matches / differs /
    undetermined (Holm over the family)."""
    ok = episodes[episodes["status"] == "ok"]
    rows = []
    for base in BASELINES:
        for r in sorted(ok.loc[ok["method"] == base, ROBOT].unique()):
            c = compare(episodes, (MT, int(r), 0), (base, int(r), 0))
            if c:
                rows.append({"against": base, ROBOT: int(r), **c})
    table = decide(rows)
    if table.empty:
        return table
    inside = (table["t_low"] <= 0) & (table["t_high"] >= 0)
    narrow = (table["t_low"] >= -margin) & (table["t_high"] <= margin)
    table["match"] = np.where(
        inside & narrow, "matches", np.where(table["p_holm"] < 0.05, "differs", "undetermined")
    )
    return table


def fewer_robot_demos(
    episodes: pd.DataFrame, human: int = 100, margin: float = MARGIN
) -> pd.DataFrame:
    """(40%) every pair (baseline at r', MT-π (human, r) with r < r'): the difference MT-π -
    baseline, ``reaches`` (its t-interval lies above -``margin``), and per (baseline, r') the
    smallest such r (``smallest``) and whether it is at most 0.6 r' (``forty_percent``)."""
    ok = episodes[episodes["status"] == "ok"]
    mt = sorted(ok.loc[(ok["method"] == MT) & (ok[HUMAN] == human), ROBOT].unique())
    rows = []
    for base in BASELINES:
        for rb in sorted(ok.loc[ok["method"] == base, ROBOT].unique()):
            for r in [x for x in mt if x < rb]:
                c = compare(episodes, (MT, int(r), human), (base, int(rb), 0))
                if c:
                    reaches = bool(c["t_low"] > -margin) if c["seeds"] > 1 else False
                    c.pop("test")
                    rows.append({"against": base, "baseline robot": int(rb), ROBOT: int(r),
                                 **c, "reaches": reaches})  # fmt: skip
    table = pd.DataFrame(rows)
    if table.empty:
        return table
    first = table[table["reaches"]].groupby(["against", "baseline robot"])[ROBOT].min()
    table["smallest"] = [first.get((a, b)) for a, b in table[["against", "baseline robot"]].values]
    table["forty_percent"] = table["smallest"] <= 0.6 * table["baseline robot"]
    return table


def trends(episodes: pd.DataFrame) -> pd.DataFrame:
    """MT-π's per-seed slopes (points per doubling) against log2(human demos > 0) at each robot
    count and against log2(robot demos) at each human count: mean, seed-bootstrap interval."""
    rates = per_seed_rates(episodes)
    if MT not in rates.index.get_level_values("method"):
        return pd.DataFrame()
    mt = rates.loc[MT]
    rows = []
    for along, fixed in ((HUMAN, ROBOT), (ROBOT, HUMAN)):
        for value in sorted(mt.index.get_level_values(fixed).unique()):
            counts, slopes = _positive_count_slopes(mt.xs(value, level=fixed))
            if not slopes:
                continue
            lo, hi = seed_bootstrap_mean(list(slopes.values()))
            rows.append(
                {"along": along, "at": f"{fixed} = {value}", "counts": counts, "seeds": len(slopes),
                 "per_seed": tuple(slopes.values()), "mean": float(np.mean(list(slopes.values()))),
                 "boot_low": lo, "boot_high": hi}
            )  # fmt: skip
    return pd.DataFrame(rows)


# ---- the page's sections ---------------------------------------------------------------------
def scaling_markdown(episodes: pd.DataFrame, robots=(5, 10), human: int = 100) -> list[str]:
    """The claims' sections of a heatmap sweep's page ([] without MT-π at two human counts)."""
    ok = episodes[(episodes["status"] == "ok") & (episodes["method"] == MT)]
    if ok.empty or ok[HUMAN].nunique() < 2:
        return []
    grid = per_seed_grid(per_seed_rates(episodes))
    parts = [
        "",
        "## Per-seed success (points, of each job's scenes)",
        "",
        *table_lines(grid.rename(columns={ROBOT: "robot", HUMAN: "human"})),
        "",
        "## The scaling claims, with the seed as the unit",
        "",
        "Each difference pairs two cells on the seeds both have (a seed draws the same robot "
        "demos in both) and the same scenes. *t*: the two-sided t-test on the per-seed "
        "differences with its 95% t-interval; *Holm*: its p adjusted within the claim's family; "
        "*sign-flip*: the exact permutation p over seeds (never below 0.25 with 3 seeds). "
        "**established** only where Holm's p < 0.05.",
    ]
    gain = human_gain(episodes, robots)
    if not gain.empty:
        shown = pd.DataFrame({
            "robot": gain[ROBOT], "human": gain[HUMAN], "per seed": gain["per_seed"].map(seeds_cell),
            "H+R - R, points [t 95%]": [interval_cell(r) for _, r in gain.iterrows()],
            "t p": gain["p"].map(p_cell), "Holm p": gain["p_holm"].map(p_cell),
            "sign-flip p": flip_cell(gain), "verdict": gain["verdict"],
        })  # fmt: skip
        parts += ["", "### (S2) Human video at few robot demos: MT-π (H+R) - MT-π (R)", ""]
        parts += table_lines(shown)
    doubling = doubling_gain(episodes, robots)
    if not doubling.empty:
        shown = pd.DataFrame({
            "robot": doubling[ROBOT], "over human": doubling["human counts"],
            "per seed": doubling["per_seed"].map(seeds_cell),
            "points per doubling [t 95%]": [interval_cell(r) for _, r in doubling.iterrows()],
            "[seed bootstrap]": [f"[{points_cell(a)}, {points_cell(b)}]"
                                 for a, b in doubling[["boot_low", "boot_high"]].values],
            "Holm p": doubling["p_holm"].map(p_cell), "verdict": doubling["verdict"],
        })  # fmt: skip
        parts += ["", "### (S2) The gain per doubling of human demos", ""]
        parts += table_lines(shown)
    match = baseline_match(episodes)
    if not match.empty:
        shown = pd.DataFrame({
            "robot": match[ROBOT], "MT-π (R) minus": match["against"],
            "per seed": match["per_seed"].map(seeds_cell),
            "points [t 95%]": [interval_cell(r) for _, r in match.iterrows()],
            "Holm p": match["p_holm"].map(p_cell), "sign-flip p": flip_cell(match),
            "match": match["match"],
        })  # fmt: skip
        parts += [
            "",
            f"### (S4) MT-π (R) against DP and ACT at equal robot demos (matches: the t-interval "
            f"holds 0 and lies inside +-{MARGIN:.0f} points)",
            "",
        ]
        parts += table_lines(shown)
    fewer = fewer_robot_demos(episodes, human)
    if not fewer.empty:
        shown = pd.DataFrame({
            "baseline": fewer["against"], "its robot demos": fewer["baseline robot"],
            f"MT-π ({human} human) robot demos": fewer[ROBOT],
            "per seed": fewer["per_seed"].map(seeds_cell),
            "MT-π - baseline [t 95%]": [interval_cell(r) for _, r in fewer.iterrows()],
            "reaches": fewer["reaches"].map({True: "yes", False: "no"}),
            "smallest that reaches": fewer["smallest"].map(lambda v: "-" if pd.isna(v) else int(v)),
            "at most 60%": fewer["forty_percent"].map({True: "yes", False: "no"}),
        })  # fmt: skip
        parts += [
            "",
            f"### (40%) MT-π with {human} human demos against the baselines at more robot demos "
            f"(reaches: the t-interval lies above -{MARGIN:.0f} points)",
            "",
        ]
        parts += table_lines(shown)
    trend = trends(episodes)
    if not trend.empty:
        shown = pd.DataFrame({
            "slope along log2": trend["along"].map({HUMAN: "human demos", ROBOT: "robot demos"}),
            "at": trend["at"].str.replace(ROBOT, "robot").str.replace(HUMAN, "human"),
            "over": trend["counts"].map(lambda c: ", ".join(str(int(x)) for x in c)),
            "per seed": trend["per_seed"].map(seeds_cell),
            "points per doubling [seed bootstrap]": [
                interval_cell(r, "boot_low", "boot_high") for _, r in trend.iterrows()],
        })  # fmt: skip
        parts += ["", "### Trends (descriptive): MT-π's success per doubling of a demo count", ""]
        parts += table_lines(shown)
    return parts
