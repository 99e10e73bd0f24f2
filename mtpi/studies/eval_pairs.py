"""The same trained models evaluated again under another setting (a control gate, an evaluation
knob), compared scene by scene with their first evaluation.

    python -m mtpi.studies.eval_pairs analysis/results/drawer_dev analysis/results/drawer_dev_reach \\
        [--by direction] [--write]

BASE and OTHER hold evaluation records (``results.json`` of kind ``eval``) in folders of the same
name: a sweep record's job (``JOB/eval/results.json``) and the same job's model evaluated again
into ``OTHER/JOB/results.json`` (``python -m mtpi.eval checkpoint=... hydra.run.dir=OTHER/JOB``)
on the same scenes (checked: every episode's scene seed must match). Per job (and ``--by``
column of the episodes, e.g. the drawer's direction): successes in each, the scenes solved in
one only, the exact McNemar p over the scenes, the episodes whose path differs (outcome or
length), the episodes of OTHER with a plan held out of reach (traced, ``control.max_reach_m``),
and how the outcomes moved (``pushed_short -> success: 2``). With ``--write``:
``OTHER/table.md``.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pandas as pd

from mtpi.analysis.stats import mcnemar
from mtpi.core.commands import bad_input_exits, command_parser
from mtpi.core.errors import UserError
from mtpi.core.records import find_records


def _episodes(root: Path) -> dict[str, list[dict]]:
    """Each evaluation's episodes below ``root``, by its job: the folder below ``root`` that
    holds it (an ``eval`` folder of a sweep job is its job's)."""
    found = {}
    for path, record in find_records(root, "eval"):
        job = path.parent.relative_to(root)
        if job.name == "eval":
            job = job.parent
        found[str(job)] = record["metrics"]["episodes"]
    return found


def paired_episodes(base: str | Path, other: str | Path) -> pd.DataFrame:
    """One row per scene of every job evaluated in both: ``job``, ``index``, the episode's task
    info (``direction``...), ``base_success`` / ``other_success`` (0/1), ``base_outcome`` /
    ``other_outcome``, ``path_differs`` (outcome or length in steps), ``other_held`` (a traced
    plan of OTHER's held out of reach, ``control.max_reach_m``)."""
    first, again = _episodes(Path(base)), _episodes(Path(other))
    jobs = sorted(set(first) & set(again))
    if not jobs:
        raise UserError(
            f"no job of {other} has an evaluation of the same name in {base}: evaluate into "
            "OTHER/JOB (hydra.run.dir), JOB a folder name of BASE"
        )
    rows = []
    for job in jobs:
        a, b = first[job], again[job]
        if [e["seed"] for e in a] != [e["seed"] for e in b]:
            raise UserError(
                f"{job}: the two evaluations ran other scenes (their scene seeds differ)"
            )
        for x, y in zip(a, b, strict=True):
            rows.append(
                {
                    "job": job,
                    "index": x["index"],
                    **(x.get("task_info") or {}),
                    "base_success": int(x["success"]),
                    "other_success": int(y["success"]),
                    "base_outcome": x["outcome"],
                    "other_outcome": y["outcome"],
                    "path_differs": (x["outcome"], x["length_steps"])
                    != (y["outcome"], y["length_steps"]),
                    "other_held": any(t.get("out_of_reach") for t in y.get("trace") or []),
                }
            )
    return pd.DataFrame(rows)


def pair_table(pairs: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """Per job (and ``by`` columns): scenes, successes in each, solved in one only, McNemar p,
    paths that differ, and the outcome moves."""
    rows = []
    for key, g in pairs.groupby(["job", *by], sort=True):
        key = key if isinstance(key, tuple) else (key,)
        base_only, other_only, p = mcnemar(
            g["base_success"].to_numpy(), g["other_success"].to_numpy()
        )
        moved = Counter(
            f"{a} -> {b}"
            for a, b in zip(g["base_outcome"], g["other_outcome"], strict=True)
            if a != b
        )
        rows.append(
            {
                **dict(zip(["job", *by], key, strict=True)),
                "scenes": len(g),
                "base": int(g["base_success"].sum()),
                "other": int(g["other_success"].sum()),
                "base only / other only": f"{base_only} / {other_only}",
                "McNemar p": round(p, 3),
                "paths differ": int(g["path_differs"].sum()),
                "held out of reach": int(g["other_held"].sum()),
                "outcomes moved": ", ".join(f"{k}: {n}" for k, n in sorted(moved.items())) or "-",
            }
        )
    return pd.DataFrame(rows)


def main(argv=None) -> None:
    p = command_parser(__doc__)
    p.add_argument("base", type=Path, help="the first evaluations (e.g. a sweep's record)")
    p.add_argument("other", type=Path, help="the same jobs' models evaluated again")
    p.add_argument("--by", default="", help="episode columns to split by, e.g. direction")
    p.add_argument("--write", action="store_true", help="keep the table as OTHER/table.md")
    a = p.parse_args(argv)
    from mtpi.analysis.report import markdown_table, write_generated

    by = [c for c in a.by.split(",") if c]
    with bad_input_exits():
        pairs = paired_episodes(a.base, a.other)
        if missing := [c for c in by if c not in pairs]:
            raise UserError(f"--by {','.join(missing)}: not an episode column ({', '.join(pairs)})")
    table = pair_table(pairs, by)
    text = f"{a.base} (base) against {a.other} (other), scene by scene:\n\n{markdown_table(table)}"
    print(text)
    if a.write:
        write_generated(a.other / "table.md", "mtpi.studies.eval_pairs", argv, text)


if __name__ == "__main__":
    main()
