"""The claims of a motion seen only in human video (the drawer: its robot demos push right, its
human video both ways; the paper's 18/20 pushing left against 0/10), decided with the seed as
the unit, from a sweep's episode rows (``load_sweep(..., episodes=True)``):

- ``with_settings``: the finished episode rows, each with its ``setting`` (labelled once; the
  functions below take its frame).
- ``direction_rates``: each setting's success per training seed and direction (points).
- ``human_demos_by_direction``: how many of each job's human demos push the human-only way.
- ``goal_table``: each setting's success on the human-only direction against the paper's
  figure (18/20 for MT-π against 0/10 for the others): a reference setting against 80%, every
  other one against 10% (descriptive, the drawer protocol's G2).
- ``human_only_claims``: on the human-only direction, a reference setting (MT-π (H+R) whose
  human demos were made with the ``matched`` style: the paper's assumption that both
  embodiments move alike) minus every other setting, paired by training seed (a seed draws the
  same demos for every method) and scene; Holm over that family (``claims.decide``).
- ``human_only_markdown``: both as a page's sections; one family per reference setting.

A setting is ``sweep.setting_labels``': ``MT-π (H+R, 100 human, style matched)``, ``MT-π (R)``,
``DP``, ``ACT``.
"""

from __future__ import annotations

import pandas as pd

from mtpi.analysis.claims import (
    decide,
    flip_cell,
    interval_cell,
    p_cell,
    paired_seeds,
    per_seed_grid,
    seeds_cell,
    table_lines,
)
from mtpi.analysis.stats import cell_estimate, format_estimate
from mtpi.analysis.sweep import scene_column, setting_labels

HUMAN_ONLY = "left"  # the direction only the human video shows (the robot demos push right)
REFERENCE_STYLE = "style matched"  # in a reference setting's label
GOAL_REFERENCE = 80  # points: a reference setting's goal on HUMAN_ONLY (the paper's 18/20)
GOAL_OTHERS = 10  # points: every other setting's ceiling there (the paper's 0/10)


def with_settings(episodes: pd.DataFrame, keys: list[str]) -> pd.DataFrame:
    """The finished jobs' episode rows with their ``setting`` (``keys``: the sweep's)."""
    ok = episodes[episodes["status"] == "ok"].drop(columns="checkpoint", errors="ignore")
    if ok.empty or "data.human_demos" not in ok or "direction" not in ok:
        return ok.iloc[0:0].assign(setting=pd.Series(dtype=object))
    return ok.assign(setting=setting_labels(ok, keys)[0])


def direction_rates(ok: pd.DataFrame) -> pd.DataFrame:
    """(setting, direction) rows of ``with_settings``' frame, one column per training seed:
    success in points."""
    return 100 * ok.groupby(["setting", "direction", "seed"])["successes"].mean().unstack("seed")


def _outcomes(ok: pd.DataFrame, setting: str, direction: str) -> pd.DataFrame:
    """(episode) x seed table of 0/1 successes of one setting on one direction."""
    cell = ok[(ok["setting"] == setting) & (ok["direction"] == direction)]
    return cell.pivot_table(index="episode", columns="seed", values="successes", aggfunc="first")


def references(ok: pd.DataFrame) -> list[str]:
    """The reference settings of ``with_settings``' frame: MT-π (H+R) with matched human demos."""
    return sorted(s for s in ok["setting"].unique() if "H+R" in s and REFERENCE_STYLE in s)


def human_demos_by_direction(ok: pd.DataFrame, direction: str = HUMAN_ONLY) -> pd.DataFrame:
    """(setting) rows of ``with_settings``' frame, one column per training seed: how many of the
    job's human training demos push ``direction`` (``sweep._training_scenes``' column), as
    ``47/100``; empty where no job recorded it."""
    column = scene_column("human", "direction", direction)
    if column not in ok:
        return pd.DataFrame()
    jobs = ok.drop_duplicates("job").dropna(subset=[column])
    jobs = jobs[jobs["data.human_demos"] > 0]
    if jobs.empty:
        return pd.DataFrame()
    counts = [c for c in jobs if c.startswith(scene_column("human", "direction"))]
    total = jobs[counts].fillna(0).sum(axis=1).astype(int)
    cells = jobs[column].astype(int).astype(str) + "/" + total.astype(str)
    grid = jobs.assign(cell=cells).pivot_table(
        index="setting", columns="seed", values="cell", aggfunc="first"
    )
    return grid.fillna("-")


def goal_table(ok: pd.DataFrame, direction: str = HUMAN_ONLY) -> pd.DataFrame:
    """(setting) rows of ``with_settings``' frame: its success on ``direction`` (mean of the
    per-seed rates with the two-level bootstrap interval), its goal (at least ``GOAL_REFERENCE``
    for a reference setting, at most ``GOAL_OTHERS`` for every other one), whether the mean
    meets it and how many seeds do."""
    refs = set(references(ok))
    rows = []
    for setting in sorted(ok["setting"].unique()):
        cell = _outcomes(ok, setting, direction)
        if cell.empty:
            continue
        estimate = cell_estimate({s: cell[s].dropna().to_numpy() for s in cell})
        rates = (100 * cell.mean()).round(6)  # points; rounded so that 10.000000002 is 10
        if setting in refs:
            goal, meets = f">= {GOAL_REFERENCE}%", lambda v: v >= GOAL_REFERENCE
        else:
            goal, meets = f"<= {GOAL_OTHERS}%", lambda v: v <= GOAL_OTHERS
        rows.append({
            "setting": setting, "success [95% CI]": format_estimate(estimate), "goal": goal,
            "mean meets it": "yes" if meets(round(100 * estimate.value, 6)) else "no",
            "seeds meeting it": f"{int(meets(rates).sum())} of {len(rates)}",
        })  # fmt: skip
    return pd.DataFrame(rows)


def human_only_claims(
    ok: pd.DataFrame, reference: str, direction: str = HUMAN_ONLY
) -> pd.DataFrame:
    """``reference`` minus each other setting of ``with_settings``' frame on ``direction``: the
    seed-level test's fields (``claims.paired_seeds``), Holm's p over the family and the
    verdict."""
    base = _outcomes(ok, reference, direction)
    rows = []
    for other in sorted(set(ok["setting"]) - {reference}):
        c = paired_seeds(base, _outcomes(ok, other, direction))
        if c:
            rows.append({"against": other, **c})
    return decide(rows)


def human_only_markdown(episodes: pd.DataFrame, keys: list[str]) -> list[str]:
    """The sections of a drawer sweep's page ([] without both directions and an H+R setting)."""
    ok = with_settings(episodes, keys)
    refs = references(ok)
    if ok.empty or ok["direction"].nunique() < 2 or not refs:
        return []
    parts = [
        "",
        "## Per-seed success by direction (points, of each job's scenes)",
        "",
        *table_lines(per_seed_grid(direction_rates(ok))),
    ]
    demos = human_demos_by_direction(ok)
    if not demos.empty:
        parts += [
            "",
            f"Human training demos pushing {HUMAN_ONLY}, of each job's human demos, per "
            "training seed:",
            "",
            *table_lines(demos.rename(columns=lambda s: f"seed {s}").reset_index()),
        ]
    goals = goal_table(ok)
    if not goals.empty:
        parts += [
            "",
            f"### Pushing {HUMAN_ONLY} against the paper's figure",
            "",
            f"The paper: 18 of 20 for MT-π against 0 of 10 for the methods without the motion "
            f"in their data; the goal: MT-π (H+R, matched) at {GOAL_REFERENCE}% or more, every "
            f"other setting at {GOAL_OTHERS}% or less. Descriptive (no test): the cell's mean "
            "over its seeds and how many seeds' rates meet it.",
            "",
            *table_lines(goals),
        ]
    for reference in refs:
        claims = human_only_claims(ok, reference)
        if claims.empty:
            continue
        shown = pd.DataFrame({
            "minus": claims["against"], "seeds": claims["seeds"],
            "per seed": claims["per_seed"].map(seeds_cell),
            "points [t 95%]": [interval_cell(r) for _, r in claims.iterrows()],
            "t p": claims["p"].map(p_cell), "Holm p": claims["p_holm"].map(p_cell),
            "sign-flip p": flip_cell(claims), "verdict": claims["verdict"],
        })  # fmt: skip
        parts += [
            "",
            f"### Pushing {HUMAN_ONLY} (only the human video shows it): {reference} minus each "
            "other setting",
            "",
            "Paired by training seed (a seed draws the same demos for every method) and scene; "
            "*t*: the two-sided t-test on the per-seed differences with its 95% t-interval; "
            "*Holm*: its p adjusted over this table's rows; *sign-flip*: the exact permutation p "
            "over seeds. **established** only where Holm's p < 0.05.",
            "",
            *table_lines(shown),
        ]
    return parts
