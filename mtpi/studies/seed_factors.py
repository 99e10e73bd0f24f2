"""What separates the jobs that solve a behaviour from those that do not: per job, its success
on a subset of its scenes beside what its record measured of its data and training, and each
measure's rank correlation with that success over the jobs.

    python -m mtpi.studies.seed_factors multirun/drawer_dev [--where direction=left] \\
        [--by collect.human.embodiment.hand_anchor] [--open-loop analysis/results/open_loop_drawer] \\
        [--out analysis/results/drawer_dev_factors]

The measures are the job rows' numbers (``mtpi.analysis.sweep.load_sweep``): its validation
errors per embodiment (``val/human/track_px``, ...), the probes (``val/domain_probe_acc``), how
many of its training demos drew each scene option (``human_direction_left``), and the count of
each failure's outcome on the chosen scenes (``n pushed_short``, ...), and with ``--open-loop``
an open-loop record's errors per store (``open-loop drawer_robot_left track_px``), with
``--along-training`` the validation error at each validation step (``val/robot/track_px @
1000``: does an early plateau foretell the outcome?). Spearman's rho
(scipy) over the jobs of each ``--by`` group and over all of them: with 5-10 jobs an exploratory
lead, not a test (a dev study's question to answer with a measurement of its own).
``--out``: ``table.md`` there, to commit.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd
from scipy.stats import spearmanr

from mtpi.analysis.convergence import validation_curve
from mtpi.analysis.report import markdown_table, write_generated
from mtpi.analysis.sweep import load_sweep
from mtpi.core.commands import bad_input_exits, command_parser
from mtpi.core.errors import UserError
from mtpi.core.records import read_record

SUCCESS = "success %"  # of the chosen scenes, per job
OUTCOME = "n "  # a column of how many of the chosen scenes ended so: ``n pushed_short``
# a job row's numbers that say nothing of the model (costs, counts of the evaluation itself)
NOT_FACTORS = ("_ms", "_s", "samples_per_s", "torch_threads", "train_starts", "/samples")


def parse_where(condition: str) -> tuple[str, str]:
    """``direction=left`` -> ``("direction", "left")``."""
    column, sep, value = condition.partition("=")
    if not sep or not column:
        raise UserError(f"--where {condition}: give COLUMN=VALUE, e.g. --where direction=left")
    return column, value


def select(episodes: pd.DataFrame, where: list[str]) -> pd.DataFrame:
    """The finished jobs' episode rows that match every ``column=value`` of ``where``."""
    ok = episodes[episodes["status"] == "ok"]
    for column, value in map(parse_where, where):
        if column not in ok:
            raise UserError(
                f"--where {column}={value}: {column} is not an episode column"
                f" ({', '.join(c for c in ('direction', 'outcome', 'perturb') if c in ok)}, ...)"
            )
        ok = ok[ok[column].astype(str) == value]
    if ok.empty:
        raise UserError(f"no finished job's episode matches {' '.join(where)}")
    return ok


def job_factors(jobs: pd.DataFrame, episodes: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """One row per job with episodes in ``episodes``: its ``by`` columns, seed, success (points)
    and outcome counts on them, and every measure of its job row (``jobs``)."""
    per_job = episodes.groupby("job").agg(scenes=("successes", "size"), k=("successes", "sum"))
    per_job[SUCCESS] = (100 * per_job["k"] / per_job["scenes"]).round(1)
    if "outcome" in episodes and episodes["outcome"].notna().any():
        outcomes = pd.crosstab(episodes["job"], episodes["outcome"]).drop(
            columns="success", errors="ignore"
        )
        per_job = per_job.join(outcomes.add_prefix(OUTCOME))
    numeric = jobs.set_index("job").select_dtypes("number")
    measures = [
        c
        for c in numeric
        if not c.endswith(NOT_FACTORS) and not c.startswith(("data.", "collect.", "ci_", "seed"))
        and c not in ("successes", "episodes", "success_rate", "task_revision")
    ]  # fmt: skip
    keys = jobs.set_index("job")[[*by, "seed"]]
    table = keys.join(per_job.drop(columns="k"), how="inner").join(numeric[measures].round(3))
    return table.dropna(axis=1, how="all").sort_values([*by, "seed"]).reset_index()


def validation_along_training(jobs: pd.Series) -> pd.DataFrame:
    """Per job (its folder), the validation error it is judged by (``convergence.METRICS``) at
    every validation along its training, as columns ``val/robot/track_px @ 1000``."""
    rows = {}
    for job in jobs:
        log = Path(job) / "train" / "metrics.jsonl"
        found = validation_curve(log) if log.exists() else None
        if found is not None:
            metric, curve = found
            rows[job] = {f"{metric} @ {step}": round(float(v), 3) for step, v in curve.items()}
    return pd.DataFrame.from_dict(rows, orient="index")


def open_loop_measures(record: str | Path, sweep: str) -> pd.DataFrame:
    """Per job (its folder name) of ``sweep`` (a folder name), from an ``mtpi.studies.open_loop``
    record: each store's open-loop ``track_px`` and ``heading`` at the job's last training step,
    as columns ``open-loop STORE track_px``."""
    res = read_record(Path(record) / "results.json") or {}
    if res.get("kind") != "open_loop":
        raise UserError(
            f"--open-loop {record}: not an open-loop record (mtpi.studies.open_loop --out)"
        )
    rows = pd.DataFrame(res["metrics"]["rows"])
    rows = rows[rows["sweep"] == sweep]  # one record may hold sweeps with the same job names
    if rows.empty:
        raise UserError(f"--open-loop {record}: it holds no job of a sweep named {sweep}")
    if "step" in rows and rows["step"].notna().any():  # the last checkpoint of each job
        rows = rows[rows["step"] == rows.groupby(["job", "store"])["step"].transform("max")]
    wide = rows.pivot_table(index="job", columns="store", values=["track_px", "heading"])
    wide.columns = [f"open-loop {store} {metric}" for metric, store in wide.columns]
    return wide.round(3)


def correlations(table: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """Spearman's rho of each measure with the success over the jobs, per ``by`` group and over
    all; a measure that does not vary within a group is left out of it."""
    groups = [("all jobs", table)]
    if by:
        groups += [(", ".join(map(str, k)), g) for k, g in table.groupby(by)]  # k: a tuple
    skip = {"job", "seed", "scenes", SUCCESS, *by}  # and the outcomes: parts of the success
    rows = []
    for name, group in groups:
        for column in [c for c in table if c not in skip and not c.startswith(OUTCOME)]:
            values = group[[column, SUCCESS]].dropna()
            if len(values) < 3 or values[column].nunique() < 2 or values[SUCCESS].nunique() < 2:
                continue
            rho, p = spearmanr(values[column], values[SUCCESS])
            rows.append({"jobs": name, "measure": column, "n": len(values),
                         "rho": round(float(rho), 2), "p": round(float(p), 3)})  # fmt: skip
    frame = pd.DataFrame(rows, columns=["jobs", "measure", "n", "rho", "p"])
    return frame.sort_values(["jobs", "p"], kind="stable").reset_index(drop=True)


def main(argv=None) -> None:
    p = command_parser(__doc__)
    p.add_argument("root", help="a sweep folder or its record")
    p.add_argument("--where", action="append", default=[], help="episode COLUMN=VALUE")
    p.add_argument("--by", default="", help="job columns to group by (comma-separated)")
    p.add_argument(
        "--open-loop", action="append", default=[], metavar="RECORD",
        help="an mtpi.studies.open_loop record whose per-job errors join the measures (repeat)",
    )  # fmt: skip
    p.add_argument(
        "--along-training", action="store_true",
        help="the validation error at every validation step too (a column per step)",
    )  # fmt: skip
    p.add_argument("--out", type=Path, help="write table.md here")
    argv = sys.argv[1:] if argv is None else list(argv)
    a = p.parse_args(argv)
    with bad_input_exits():
        by = [c for c in a.by.split(",") if c]
        for condition in a.where:
            parse_where(condition)
        jobs = load_sweep(a.root)
        missing = [c for c in by if c not in jobs]
        if missing:
            raise UserError(f"--by {','.join(missing)}: not a column of these jobs")
        table = job_factors(jobs, select(load_sweep(a.root, episodes=True), a.where), by)
        if a.along_training:
            table = table.join(validation_along_training(table["job"]), on="job")
        table["job"] = table["job"].map(lambda job: Path(job).name)  # its folder in the sweep
        for record in a.open_loop:
            table = table.join(open_loop_measures(record, Path(a.root).name), on="job")
        scenes = " ".join(a.where) or "all scenes"
        body = (
            f"## Per job, on {scenes}\n\n{markdown_table(table)}\n\n"
            f"## Spearman's rho of each measure with the success\n\n"
            f"{markdown_table(correlations(table, by))}"
        )
        print(body)
        if a.out is not None:
            write_generated(a.out / "table.md", "mtpi.studies.seed_factors", argv, body)


if __name__ == "__main__":
    main()
