"""A protocol's claims decided with the seed as the unit: two cells paired on the seeds both have
and the scenes both ran (``paired_seeds``), Holm over a claim's family and each row's wording
(``decide``), and the cells of the claims' tables (``points_cell``, ``interval_cell``, ...).
Used by the heatmap's (``scaling``) and the drawer's (``human_only``) claims."""

from __future__ import annotations

import numpy as np
import pandas as pd

from mtpi.analysis.stats import holm, seed_test


def paired_seeds(ta: pd.DataFrame, tb: pd.DataFrame) -> dict | None:
    """``ta`` minus ``tb``, two (episode) x seed tables of 0/1 successes, on the seeds both have
    (each seed's difference: its mean over the scenes both ran, points): the seed-level test's
    fields, or None where they share no seed."""
    seeds = sorted(set(ta.columns) & set(tb.columns))
    if not seeds:
        return None
    diffs = []
    for s in seeds:
        both = pd.concat([ta[s], tb[s]], axis=1, keys=["a", "b"]).dropna()
        diffs.append(100 * (both["a"].mean() - both["b"].mean()))
    t = seed_test(np.round(diffs, 9))  # 14.000000000000002 -> 14
    return {
        "seeds": len(seeds),
        "per_seed": t.per_seed,
        "mean": t.mean,
        "t_low": t.low,
        "t_high": t.high,
        "p": t.p,
        "sign_flip_p": t.sign_flip_p,
        "agree": t.agree,
        "test": t,
    }


def decide(rows: list[dict]) -> pd.DataFrame:
    """Holm over the family (the rows), and each row's wording."""
    table = pd.DataFrame(rows)
    if table.empty:
        return table
    table["p_holm"] = holm(table["p"].to_numpy())
    table["verdict"] = [
        r["test"].wording(r["p_holm"]) if not np.isnan(r["p_holm"]) else r["test"].wording()
        for _, r in table.iterrows()
    ]
    return table.drop(columns="test")


def points_cell(v: float) -> str:
    return "-" if v is None or np.isnan(v) else f"{v:+.0f}"


def seeds_cell(values) -> str:
    return ", ".join(f"{v:+.0f}" for v in values)


def interval_cell(row, lo="t_low", hi="t_high") -> str:
    return f"{points_cell(row['mean'])} [{points_cell(row[lo])}, {points_cell(row[hi])}]"


def p_cell(v: float) -> str:
    return "-" if v is None or np.isnan(v) else f"{v:.3f}"


def flip_cell(table: pd.DataFrame) -> list[str]:
    """The sign-flip p where there are seeds to flip (one seed: -)."""
    return [p_cell(p) if n > 1 else "-" for p, n in table[["sign_flip_p", "seeds"]].values]


def table_lines(frame: pd.DataFrame) -> list[str]:
    cols = list(frame.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(map(str, row)) + " |" for row in frame.itertuples(False)]
    return lines


def per_seed_grid(rates: pd.DataFrame) -> pd.DataFrame:
    """A (cell) x seed table of rates (points) as a page shows it: the mean over seeds, then
    each seed's rate rounded (``-`` where the seed has no job)."""
    grid = rates.map(lambda v: "-" if pd.isna(v) else f"{v:.0f}")
    grid.columns = [f"seed {s}" for s in grid.columns]
    grid.insert(0, "mean", rates.mean(axis=1).round(1))
    return grid.reset_index()
