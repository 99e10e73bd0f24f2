"""Load run results (``results.json`` files) into pandas DataFrames for tables and plots.

    python -m mtpi.analysis.results multirun/oracle_noise/DATE --rows task,direction --cols policy.noise_px

Every run writes ``results.json`` (DESIGN.md); analysis reads only those. ``load_episodes`` gives
one row per evaluated episode with the run's config-group choices (``loss``, ``retarget``, ...)
and overrides as columns (``task``, ``policy.noise_px``,
...) and the episode's ``task_info`` (e.g. the drawer ``direction``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pandas as pd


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
                }
            )
    if not rows:
        raise FileNotFoundError(f"no evaluation results.json with episodes below {root}")
    return pd.DataFrame(rows)


def success_table(df: pd.DataFrame, rows: list[str], cols: list[str]) -> pd.DataFrame:
    """Success rate (%) and episode count per cell, e.g. rows=[task, direction], cols=[noise]."""
    g = df.groupby(rows + cols)["success"]
    table = (100 * g.mean()).round(0).astype(int).astype(str) + "% (" + g.size().astype(str) + ")"
    return table.unstack(cols)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description="success-rate table from results.json files")
    p.add_argument("root")
    p.add_argument("--rows", default="task")
    p.add_argument("--cols", default="policy.noise_px")
    a = p.parse_args(argv)
    df = load_episodes(a.root)
    rows = [r for r in a.rows.split(",") if r in df.columns]
    df = df.fillna({r: "-" for r in rows})
    print(success_table(df, rows, a.cols.split(",")).to_string())


if __name__ == "__main__":
    main()
