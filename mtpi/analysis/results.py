"""Load run results (``results.json`` files) into pandas DataFrames for tables and plots.

    python -m mtpi.analysis.results multirun/oracle_noise/DATE --rows task,direction --cols policy.noise_px
    python -m mtpi.analysis.results multirun/quickstart_ablations/DATE --rows loss --cols retarget \
        --metrics val/robot/track_px,val/domain_probe_acc

Every run writes ``results.json`` (docs/architecture.md); analysis reads only those. ``load_episodes`` gives
one row per evaluated episode with the run's config-group choices (``loss``, ``retarget``, ...)
and overrides as columns (``task``, ``policy.noise_px``,
...) and the episode's ``task_info`` (e.g. the drawer ``direction``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pandas as pd

from mtpi.analysis.stats import wilson_interval


def _overrides(items: list[str]) -> dict:
    out = {}
    for item in items:
        key, _, value = item.lstrip("+~").partition("=")
        out[key] = value
    return out


def load_episodes(root: str | Path) -> pd.DataFrame:
    """One row per episode of every evaluation ``results.json`` below ``root``."""
    rows = []
    for path in sorted(Path(root).rglob("results.json")):
        res = json.loads(path.read_text())
        metrics = res.get("metrics") or {}
        base = {
            "run": str(path.parent),
            "status": res.get("status"),
            **res.get("choices", {}),  # every config group's option, overridden or default
            **_overrides(res.get("overrides", [])),
        }
        base.setdefault("task", metrics.get("task"))
        for ep in metrics.get("episodes", []):
            rows.append(
                {
                    **base,
                    **ep.get("task_info", {}),
                    **{k: ep[k] for k in ("index", "seed", "success", "length_steps")},
                    **{k: ep[k] for k in ("outcome", "stuck") if k in ep},
                }
            )
    if not rows:
        raise FileNotFoundError(f"no evaluation results.json with episodes below {root}")
    return pd.DataFrame(rows)


def _cell(s: pd.Series) -> str:
    k, n = int(s.sum()), len(s)
    lo, hi = wilson_interval(k, n)
    return f"{100 * k / n:.0f}% [{100 * lo:.0f}, {100 * hi:.0f}] ({k}/{n})"


def success_table(df: pd.DataFrame, rows: list[str], cols: list[str]) -> pd.DataFrame:
    """Success rate, its 95% Wilson interval and the episode count per cell, e.g.
    rows=[task, direction], cols=[noise]: ``94% [84, 98] (47/50)``."""
    return df.groupby(rows + cols)["success"].apply(_cell).unstack(cols)


def load_runs(root: str | Path) -> pd.DataFrame:
    """One row per training run below ``root`` (each ``results.json`` written by the training
    pipeline, also inside ``mtpi.run``'s ``train/``): its choices and overrides as columns, then
    every metric (``val/robot/track_px``, ``val/domain_probe_acc``, ...), ``domain_probe_init``
    and the number of alarms."""
    rows = []
    for path in sorted(Path(root).rglob("results.json")):
        res = json.loads(path.read_text())
        if "diagnostics" not in res:  # not a training run's (or from before diagnostics existed)
            continue
        metrics, diag = res.get("metrics") or {}, res["diagnostics"]
        rows.append(
            {
                "run": str(path.parent),
                **res.get("choices", {}),
                **_overrides(res.get("overrides", [])),
                **{k: v for k, v in metrics.items() if isinstance(v, int | float)},
                "domain_probe_init": diag.get("domain_probe_init"),
                "alarms": len(diag.get("alarms", [])),
            }
        )
    return pd.DataFrame(rows)


def outcome_table(df: pd.DataFrame, rows: list[str]) -> pd.DataFrame:
    """Episodes per outcome (columns, the failure stages and ``success``) for each row group."""
    if "outcome" not in df.columns:
        raise KeyError("these results have no per-episode outcome (evaluated before outcomes)")
    return df.groupby(rows)["outcome"].value_counts().unstack(fill_value=0)


def metrics_table(df: pd.DataFrame, rows: list[str], cols: list[str], metrics: list[str]):
    """Mean of each metric per cell (over seeds / repeated runs), one column block per metric."""
    missing = [m for m in metrics if m not in df.columns]
    if missing:
        raise KeyError(f"no runs report {', '.join(missing)}; known: {', '.join(df.columns)}")
    return df.groupby(rows + cols)[metrics].mean().unstack(cols).round(3)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description="success-rate table from results.json files")
    p.add_argument("root")
    p.add_argument("--rows", default="task")
    p.add_argument("--cols", default="policy.noise_px")
    p.add_argument(
        "--metrics", default="", help="training metrics to tabulate too, comma-separated"
    )
    a = p.parse_args(argv)
    df = load_episodes(a.root)
    rows = [r for r in a.rows.split(",") if r in df.columns]
    df = df.fillna({r: "-" for r in rows})
    print("closed-loop success [95% Wilson interval] (successes/episodes)")
    print(success_table(df, rows, a.cols.split(",")).to_string())
    if "outcome" in df.columns:
        print()
        print("episodes per outcome")
        print(outcome_table(df, rows + a.cols.split(",")).to_string())
    if a.metrics:
        runs = load_runs(a.root).fillna({r: "-" for r in rows})
        print()
        print(metrics_table(runs, rows, a.cols.split(","), a.metrics.split(",")).to_string())


if __name__ == "__main__":
    main()
