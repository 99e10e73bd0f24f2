"""What an early stop for a still arm (``evaluate.stop_still_s``) would cost and save, counted
from evaluations that ran without it.

    python -m mtpi.studies.still_stop analysis/results multirun/heatmap_mini/DATE

Every episode records, per window of ``mtpi.sim.outcomes.STILL_WINDOWS_S``, the first step at
which the arm, once it had moved, had stood still that long (``first_still_step``). A stop of
that window would have ended the episode there: a success that had such a step is a success
lost; a failure ends at that step instead of at its last. Episodes evaluated with a stop on
(``stopped_stuck``) or before the field existed are left out (their later steps are unknown).
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from mtpi.core.commands import command_parser
from mtpi.core.errors import exit_with_error
from mtpi.core.records import find_records
from mtpi.sim.outcomes import STILL_WINDOWS_S


def still_episodes(roots: list[str | Path]) -> pd.DataFrame:
    """One row per unstopped episode that records ``first_still_step``: success, length_steps
    and a ``still_W`` column (first still step or NaN) per window W (s)."""
    rows = []
    for root in roots:
        for path, record in find_records(root, "eval"):
            episodes = (record.get("metrics") or {}).get("episodes", [])
            for ep in episodes:
                if "first_still_step" not in ep or ep.get("stopped_stuck"):
                    continue
                still = {f"still_{w}": step for w, step in ep["first_still_step"].items()}
                row = {k: ep[k] for k in ("success", "length_steps")}
                rows.append({"run": str(path.parent), **row, **still})
    return pd.DataFrame(rows)


def stop_table(episodes: pd.DataFrame) -> pd.DataFrame:
    """Per window (s): successes lost, failures ended early, share of evaluated steps saved."""
    rows = []
    total = episodes["length_steps"].sum()
    for w in STILL_WINDOWS_S:
        col = f"still_{w:g}"
        if col not in episodes:
            continue
        hit = episodes[col].notna()
        fail = hit & ~episodes["success"]
        saved = (episodes.loc[fail, "length_steps"] - episodes.loc[fail, col]).sum()
        rows.append(
            {
                "window_s": w,
                "successes_lost": int((hit & episodes["success"]).sum()),
                "successes": int(episodes["success"].sum()),
                "failures_ended": int(fail.sum()),
                "failures": int((~episodes["success"]).sum()),
                "steps_saved": float(saved / total) if total else 0.0,
            }
        )
    return pd.DataFrame(rows)


def main(argv: list[str] | None = None) -> None:
    ap = command_parser(__doc__)
    ap.add_argument("roots", nargs="+", help="folders searched for results.json")
    args = ap.parse_args(argv)
    episodes = still_episodes(args.roots)
    if episodes.empty:
        exit_with_error(
            "no unstopped episode below these folders records first_still_step; "
            "evaluate with evaluate.stop_still_s=0 (mtpi >= 0.3) first"
        )
    print(f"{len(episodes)} episodes of {episodes['run'].nunique()} evaluations")
    print(stop_table(episodes).to_string(index=False, float_format=lambda x: f"{x:.3f}"))


if __name__ == "__main__":
    main()
