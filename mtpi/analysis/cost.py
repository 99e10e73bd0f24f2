"""What a sweep's finished jobs cost: each job's training hours over every process that trained
it, the wall and core hours of the process that finished it, per method and in all (a page's
"Cost" section, from ``load_sweep``'s rows)."""

from __future__ import annotations

import pandas as pd

from mtpi.analysis.claims import table_lines


def _hours(seconds) -> str:
    return "-" if seconds is None or pd.isna(seconds) else f"{seconds / 3600:.2f}"


def cost_markdown(ok: pd.DataFrame, keys: list[str]) -> list[str]:
    """The finished jobs ``ok`` (a row each), by method and one by one, and the sweep's total;
    ``keys``: the sweep's coordinates (the per-job table's columns where jobs have them).
    Nothing for jobs from before ``core_s`` was recorded."""
    if "core_total_s" not in ok or ok["core_total_s"].isna().all():
        return []
    # the job's coordinates (a drawer's ``direction`` is an episode's, not a job's)
    seed = ["seed"] if "seed" in ok and "seed" not in keys else []
    coords = [k for k in keys if k in ok] + seed
    ok = ok.sort_values(["method", *coords])
    sums = {c: ok[c].sum() for c in ("train_log_s", "wall_total_s", "core_total_s")}
    by = ok.groupby("method").agg(
        jobs=("job", "size"),
        train=("train_log_s", "sum"),
        wall=("wall_total_s", "sum"),
        core=("core_total_s", "sum"),
    )
    summary = pd.DataFrame(
        {
            "method": by.index,
            "jobs": by["jobs"].to_numpy(),
            "training h, every start": [_hours(s) for s in by["train"]],
            "last processes: wall h": [_hours(s) for s in by["wall"]],
            "core h": [_hours(s) for s in by["core"]],
        }
    )
    table = ok[["method", *coords]].copy()
    table["training starts"] = ok["train_starts"].fillna(0).astype(int)
    table["training h, every start"] = [_hours(s) for s in ok["train_log_s"]]
    table["last process: wall h"] = [_hours(s) for s in ok["wall_total_s"]]
    table["last process: core h"] = [_hours(s) for s in ok["core_total_s"]]
    if "cpu_model" in ok and ok["cpu_model"].nunique() > 1:  # a campaign over machine classes
        table["chip"] = ok["cpu_model"].fillna("not recorded")
    return [
        "",
        "## Cost per job",
        "",
        "Hours of each finished job: training over every process that trained it (a job "
        "resumed after a kill has several starts), and the wall and CPU time (core hours: "
        "user + system over the process and its workers) of the process that finished it. A "
        "resumed job's earlier processes count in its training hours only.",
        "",
        *table_lines(summary),
        "",
        *table_lines(table),
        "",
        f"In all, {len(ok)} finished jobs: {_hours(sums['train_log_s'])} h of training over "
        f"every start; their last processes {_hours(sums['wall_total_s'])} wall hours and "
        f"{_hours(sums['core_total_s'])} core hours.",
    ]
