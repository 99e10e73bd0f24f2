"""Where a trained policy's drawer push loses the door, from traced closed-loop episodes
(``mtpi.eval ... trace=true``): per pushing episode, where the gripper was against the door while
the door moved, and how far the door came.

    python -m mtpi.eval checkpoint=PATH task=drawer num_episodes=100 split=test \\
        'episodes=[4,7,14]' trace=true hydra.run.dir=OUT
    python -m mtpi.studies.push_trace analysis/results/drawer_push_trace [--write]

Reads every evaluation ``results.json`` with traced drawer episodes below the folder. Per
episode that moved the door: ``door_start_cm`` / ``door_end_cm`` (how far open, cm, at the
start and the episode's end), over the plans during which the door moved (by ``STILL_M`` or
more, one plan to the next): ``beside_cm`` the grip site's median distance from the door's
mid-plane across the push (x, cm; the scripted push runs 0.5 cm off it, the door is 2.4 cm
thick) and ``over_top_cm`` the grip site's height over the door's top edge when the door last
moved (cm; the scripted push holds it 1.9 cm below, ``DRAWER_PUSH_HEIGHT``, the leading
finger meeting the door's upper part). ``--write`` keeps the table and its medians per outcome as ``table.md`` there.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from mtpi.core.commands import bad_input_exits, command_parser
from mtpi.core.errors import UserError

STILL_M = 0.001  # door motion between two plans below this is no motion
MOVED_M = 0.005  # a door that moved less than this was never pushed


def push_rows(episodes: list[dict], door_top: float) -> list[dict]:
    """One row per traced drawer episode that moved the door (module doc); ``door_top`` the
    door's top edge, world z in metres."""
    rows = []
    for e in episodes:
        trace = e.get("trace") or []
        if not trace or "object_pos" not in trace[0]:
            continue
        door = np.array([p["object_pos"] for p in trace])  # (T, 3) m, y = 0: closed
        grip = np.array([p["grip_pos"] for p in trace])  # (T, 3) m
        if np.abs(door[:, 1] - door[0, 1]).max() < MOVED_M:
            continue
        moving = np.flatnonzero(np.abs(np.diff(door[:, 1])) >= STILL_M)
        push = slice(moving[0], moving[-1] + 2)  # the plans from the door's first move to its last
        rows.append(
            {
                "episode": e["index"],
                "direction": e["task_info"]["direction"],
                "outcome": e["outcome"],
                "door_start_cm": round(100 * abs(door[0, 1]), 1),
                "door_end_cm": e["door_open_cm"],
                "beside_cm": round(100 * float(np.median((grip - door)[push, 0])), 1),
                "over_top_cm": round(100 * float(grip[moving[-1] + 1, 2] - door_top), 1),
            }
        )
    return rows


def push_table(folder: str | Path) -> pd.DataFrame:
    """The rows of every traced drawer evaluation below ``folder``, with its ``run``."""
    from mtpi.core.records import find_records
    from mtpi.sim.tasks.drawer.env import DrawerEnv

    frames = []
    for path, record in find_records(folder, "eval"):
        metrics = record.get("metrics") or {}
        if metrics.get("task") != "drawer":
            continue
        rows = push_rows(metrics.get("episodes", []), DrawerEnv.door_top())
        frames += [{"run": str(path.parent.relative_to(folder)), **r} for r in rows]
    if not frames:
        raise UserError(
            f"no traced drawer episode that moved the door below {folder}: evaluate with "
            "task=drawer trace=true"
        )
    return pd.DataFrame(frames)


def push_summary(table: pd.DataFrame) -> pd.DataFrame:
    """Per run, direction and outcome: the episodes and the medians of the table's figures."""
    figures = ["door_start_cm", "door_end_cm", "beside_cm", "over_top_cm"]
    groups = table.groupby(["run", "direction", "outcome"], sort=True)
    return groups[figures].median().round(1).assign(episodes=groups.size()).reset_index()


def main(argv=None) -> None:
    p = command_parser(__doc__)
    p.add_argument("folder", help="a folder with traced drawer evaluations (results.json)")
    p.add_argument("--write", action="store_true", help="keep the table as FOLDER/table.md")
    a = p.parse_args(argv)
    from mtpi.analysis.report import markdown_table, write_generated

    with bad_input_exits():
        rows = push_table(a.folder)
    table = (
        f"Medians per run, direction and outcome:\n\n{markdown_table(push_summary(rows))}\n\n"
        f"Per episode:\n\n{markdown_table(rows)}"
    )
    print(table)
    if a.write:
        write_generated(Path(a.folder) / "table.md", "mtpi.studies.push_trace", argv, table)


if __name__ == "__main__":
    main()
