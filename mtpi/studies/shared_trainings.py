"""Which jobs of a record trained exactly as a job of another record: the same training log (every
logged value at every logged step, the clocks aside), so the same model, evaluated in each record
on its own scenes. A pre-registered run whose models a dev study already trained and looked at
measures those models again on fresh scenes; it does not train new ones.

    python -m mtpi.studies.shared_trainings analysis/results/drawer_final analysis/results/drawer_dev \\
        [--by direction] [--out analysis/results/drawer_final_shared]

RECORD and each OTHER are sweep folders (job folders with ``.hydra/overrides.yaml``). Per job of
RECORD whose training log equals one of OTHER's: both jobs, the steps logged, and each one's
closed-loop successes on its own scenes (``k/n``, per ``--by`` value of the episodes' task
info, e.g. the drawer's direction). ``--out``: ``table.md`` there, to commit.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import pandas as pd

from mtpi.analysis.sweep import job_folders
from mtpi.core.commands import bad_input_exits, command_parser
from mtpi.core.errors import UserError
from mtpi.core.records import read_record
from mtpi.training.loggers import CLOCK_METRICS, metrics_by_step


def training_log(job: Path) -> dict[int, dict]:
    """A job's ``train/metrics.jsonl`` as step -> logged values, clocks left out; {} without a
    log. A line cut by a kill is skipped; a step logged by two processes (a resumed run) merges."""
    log = metrics_by_step(job / "train" / "metrics.jsonl")
    values = {s: {k: v for k, v in row.items() if k not in CLOCK_METRICS} for s, row in log.items()}
    return {step: row for step, row in values.items() if row}


def fingerprint(log: dict[int, dict]) -> str:
    """A digest of every logged value at every step: equal for equal logs, exactly."""
    text = json.dumps(sorted((step, sorted(v.items())) for step, v in log.items()))
    return hashlib.sha256(text.encode()).hexdigest()


def successes(job: Path, by: str) -> dict[str, str]:
    """The job's closed-loop successes on its scenes, ``k/n`` per value of the episodes'
    ``task_info[by]`` (all scenes under ``all`` when ``by`` is empty)."""
    evaluation = read_record(job / "eval" / "results.json")
    if evaluation is None:
        return {}
    counts: dict[str, list[int]] = {}
    for e in evaluation["metrics"]["episodes"]:
        key = str((e.get("task_info") or {}).get(by, "?")) if by else "all"
        counts.setdefault(key, []).append(int(e["success"]))
    return {k: f"{sum(v)}/{len(v)}" for k, v in sorted(counts.items())}


def shared_trainings(record: Path, others: list[Path], by: str = "") -> pd.DataFrame:
    """One row per job of ``record`` whose training log equals a job's of one of ``others``:
    ``job``, ``same training``, ``steps``, and ``here: V`` / ``there: V`` successes per value
    ``V`` of ``by``."""
    trained = {}
    for other in others:
        for job in job_folders(other):
            if log := training_log(job):
                trained.setdefault(fingerprint(log), job)
    logs = {job: log for job in job_folders(record) if (log := training_log(job))}
    if not logs:
        raise UserError(f"no job below {record} has a training log (train/metrics.jsonl)")
    rows = []
    for job, log in logs.items():
        twin = trained.get(fingerprint(log))
        if twin is None:
            continue
        here, there = successes(job, by), successes(twin, by)
        rows.append(
            {
                "job": job.name,
                "same training": f"{twin.parent.name}/{twin.name}",
                "steps": len(log),
                **{f"here: {k}": v for k, v in here.items()},
                **{f"there: {k}": v for k, v in there.items()},
            }
        )
    return pd.DataFrame(rows)


def main(argv=None) -> None:
    p = command_parser(__doc__)
    p.add_argument("record", type=Path, help="the sweep record whose trainings to look up")
    p.add_argument("others", type=Path, nargs="+", help="the records to look them up in")
    p.add_argument("--by", default="", help="an episode's task info to split successes by")
    p.add_argument("--out", type=Path, help="write the table to OUT/table.md")
    a = p.parse_args(argv)
    from mtpi.analysis.report import markdown_table, write_generated

    with bad_input_exits():
        for folder in (a.record, *a.others):
            if not folder.is_dir():
                raise UserError(f"{folder} is not a folder: name a sweep record")
        table = shared_trainings(a.record, a.others, a.by)
    if table.empty:
        text = f"No job of {a.record} trained as a job of {', '.join(map(str, a.others))} did."
    else:
        text = (
            f"Jobs of {a.record} whose training log (every logged value at every step) equals a"
            f" job's of {', '.join(map(str, a.others))}: the same model, evaluated in each record"
            f" on its own scenes (successes k/n).\n\n{markdown_table(table)}"
        )
    print(text)
    if a.out:
        write_generated(a.out / "table.md", "mtpi.studies.shared_trainings", argv, text)


if __name__ == "__main__":
    main()
