"""What happens after the grasp, in the tasks that carry an item (lift, serve): per cell, how
many episodes grasped it, how many of those succeeded, and how far the gripper tilted away
from vertical on the way (its approach axis from where it pointed at the start,
``max_tilt_deg``, ``mtpi.sim.outcomes``; every demonstrator keeps it vertical, turning only
about it).

    python -m mtpi.studies.after_grasp analysis/results/heatmap_cpu --where data.human_demos=0 \\
        [--by method,data.robot_demos] [--out analysis/results/heatmap_after_grasp]

An episode *grasped* unless its outcome is ``never_grasped``. Columns: ``scenes``; ``success``;
``grasped``; the successes of the grasped; the grasped episodes' median largest tilt (degrees,
of the successes and of the failures); how many grasped episodes tilted more than
``TILTED_DEG``; the successes of those that stayed within ``UPRIGHT_DEG``; the failed grasps'
median final distance of the item from its goal where the task records one (serve:
``item_to_plate_cm``).
``--out``: ``table.md`` there, to commit.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from mtpi.analysis.report import markdown_table, write_generated
from mtpi.analysis.sweep import load_sweep
from mtpi.core.commands import bad_input_exits, command_parser
from mtpi.core.errors import UserError
from mtpi.studies.seed_factors import select

UPRIGHT_DEG = 10.0  # a grasp that stayed this close to vertical
TILTED_DEG = 30.0  # one that tilted further than this
NEVER = "never_grasped"
GOAL_CM = ("item_to_plate_cm",)  # an item's final distance from its goal, per task that has one


def _count(k: int, n: int) -> str:
    return f"{k}/{n}" if n else "-"


def after_grasp_table(episodes: pd.DataFrame, by: list[str]) -> pd.DataFrame:
    """One row per ``by`` group of finished episodes (columns ``success_rate`` 0/1,
    ``outcome``, ``max_tilt_deg``; a ``GOAL_CM`` column where recorded): the counts and
    medians of the module's docstring."""
    missing = [c for c in ("outcome", "max_tilt_deg") if c not in episodes]
    if missing:
        raise UserError(
            f"these episodes record no {', '.join(missing)}: evaluate a carrying task "
            "(lift, serve) with mtpi >= 0.3"
        )
    rows = []
    for key, group in episodes.groupby(by, sort=True):
        won = group["success_rate"] == 1
        grasped = group["outcome"] != NEVER
        tilt = group["max_tilt_deg"]
        upright = grasped & (tilt <= UPRIGHT_DEG)
        row = dict(zip(by, key, strict=True))  # grouped by a list: key is a tuple
        row |= {
            "scenes": len(group),
            "success": int(won.sum()),
            "grasped": int(grasped.sum()),
            "success of grasped": _count(int((won & grasped).sum()), int(grasped.sum())),
            "median tilt °, successes": tilt[grasped & won].median(),
            "median tilt °, failed grasps": tilt[grasped & ~won].median(),
            f"grasped, tilted > {TILTED_DEG:g}°": int((grasped & (tilt > TILTED_DEG)).sum()),
            f"success of grasped within {UPRIGHT_DEG:g}°": _count(
                int((upright & won).sum()), int(upright.sum())
            ),
        }
        for goal in (g for g in GOAL_CM if g in group):
            row[f"median {goal}, failed grasps"] = group.loc[grasped & ~won, goal].median()
        rows.append(row)
    return pd.DataFrame(rows).round(1)


def main(argv=None) -> None:
    p = command_parser(__doc__)
    p.add_argument("root", help="a sweep folder or its record")
    p.add_argument("--where", action="append", default=[], help="episode COLUMN=VALUE")
    p.add_argument("--by", default="method,data.robot_demos", help="columns to group by")
    p.add_argument("--out", type=Path, help="write table.md here")
    argv = sys.argv[1:] if argv is None else list(argv)
    a = p.parse_args(argv)
    with bad_input_exits():
        by = [c for c in a.by.split(",") if c]
        episodes = select(load_sweep(a.root, episodes=True), a.where)
        missing = [c for c in by if c not in episodes]
        if not by or missing:
            raise UserError(f"--by {a.by}: not a column of these episodes (e.g. method)")
        table = after_grasp_table(episodes, by)
        scenes = " ".join(a.where) or "all scenes"
        body = f"## After the grasp, on {scenes} of {Path(a.root).name}\n\n{markdown_table(table)}"
        print(body)
        if a.out is not None:
            write_generated(a.out / "table.md", "mtpi.studies.after_grasp", argv, body)


if __name__ == "__main__":
    main()
