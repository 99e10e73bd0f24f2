"""A sweep's figures and summary, from its folder alone.

    python -m mtpi.analysis.report multirun/heatmap_mini [--out DIR]

Writes into ``SWEEP/report`` (or ``--out``): ``jobs.csv`` (a row per job, ``sweep.load_sweep``),
``cells.csv``, ``summary.md`` (the cells with 95% intervals and the seed spread, jobs not
finished and why, timings per method) and ``heatmap.png`` when both the robot and the human
demo counts are swept, else ``success.png`` (bars per swept value and method).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

from mtpi.analysis.figures import HUMAN, ROBOT, bars, heatmap
from mtpi.analysis.sweep import cell_summary, format_rate, load_sweep

NOT_CELL = {"seed", "experiment", "policy"}  # seeds pool into a cell; the method column names it


def swept_keys(df: pd.DataFrame) -> list[str]:
    """The overrides that vary across the jobs: a cell's coordinates besides its method. A key
    that each method has one value of (the checkpoint of each method under test) names no more
    than the method does."""
    keys = dict.fromkeys(k for ks in df["overridden"].dropna() for k in ks.split(",") if k)
    by_method = df.groupby("method", dropna=False)
    return [
        k
        for k in keys
        if k not in NOT_CELL
        and df[k].nunique(dropna=False) > 1
        and by_method[k].nunique(dropna=False).max() > 1
    ]


def splits(df: pd.DataFrame) -> str:
    """Which test split(s) the finished jobs ran (``test``, ``dev``, or ``dev and test``)."""
    found = sorted(df["split"].dropna().unique()) if "split" in df else []
    return " and ".join(found) if found else "unrecorded-split"


def markdown_table(frame: pd.DataFrame) -> str:
    cols = list(frame.columns)
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(str(v) for v in row) + " |" for row in frame.itertuples(False)]
    return "\n".join(lines)


def summary_markdown(root: Path, df: pd.DataFrame, cells: pd.DataFrame, keys: list[str]) -> str:
    status = df["status"].value_counts().to_dict()
    table = cells[["method", *keys]].copy()
    table["success [95% CI] (k/n, seeds)"] = cells.apply(format_rate, axis=1)
    table["seed std"] = ["-" if pd.isna(s) else f"{100 * s:.0f}" for s in cells["seed_std"]]
    table["not finished"] = cells["failed"] + cells["incomplete"]
    parts = [
        f"# Sweep {root}",
        "",
        "Jobs: " + ", ".join(f"{n} {s}" for s, n in sorted(status.items())),
        "",
        f"Closed-loop success on the {splits(df)} scenes: the mean over training seeds of the "
        "per-seed rates, 95% interval from a two-level bootstrap (seeds, then scenes); a cell "
        "with one seed has the Wilson interval of its scenes (seed variance unknown). Beside it "
        "the standard deviation of the per-seed rates (points).",
        "",
        markdown_table(table),
    ]
    bad = df[df["status"].isin(["failed", "incomplete"])]
    if len(bad):
        parts += ["", "## Jobs not finished", ""]
        parts += [
            f"- `{j}`: {s}" + (f" ({e})" if e else "")
            for j, s, e in bad[["job", "status", "error"]].itertuples(False)
        ]
    ok = df[df["status"] == "ok"]
    if len(ok):
        timing = ok.groupby("method")[
            ["policy_ms", "render_ms", "samples_per_s", "wall_train_s", "wall_eval_s"]
        ].median()
        parts += [
            "",
            "## Timings (median per job)",
            "",
            markdown_table(timing.round(1).reset_index()),
        ]
    return "\n".join(parts) + "\n"


def write_report(root: str | Path, out: str | Path | None = None) -> Path:
    """The report files of the sweep below ``root``; returns their folder."""
    root = Path(root)
    out = Path(out) if out else root / "report"
    out.mkdir(parents=True, exist_ok=True)
    df = load_sweep(root)
    keys = swept_keys(df)
    df.to_csv(out / "jobs.csv", index=False)
    episodes = load_sweep(root, episodes=True)
    split = "direction" in episodes and episodes["direction"].nunique() > 1  # the drawer's
    cells = cell_summary(episodes, ["method", *keys, "direction"] if split else ["method", *keys])
    cells.to_csv(out / "cells.csv", index=False)
    (out / "summary.md").write_text(
        summary_markdown(root, df, cells, [*keys, "direction"] if split else keys)
    )
    if ROBOT in keys and HUMAN in keys and not split:
        heatmap(cells).savefig(out / "heatmap.png", dpi=120)
    elif keys or split:
        x = "direction" if split else keys[0]  # the bars' groups; a bar per method and the rest
        label = cells["method"].astype(str)
        for k in keys:
            if k != x:
                label += ", " + k.split(".")[-1] + "=" + cells[k].astype(str)
        bars(cells.assign(label=label), x, "label").savefig(out / "success.png", dpi=120)
    return out


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("sweep", help="a sweep folder (multirun/NAME)")
    p.add_argument("--out", default=None, help="where to write (default SWEEP/report)")
    a = p.parse_args(argv)
    try:
        out = write_report(a.sweep, a.out)
    except FileNotFoundError as e:
        raise SystemExit(f"error: {e}") from None
    print((out / "summary.md").read_text())
    print(f"report: {out}")


if __name__ == "__main__":
    main()
