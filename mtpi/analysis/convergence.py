"""Has training converged? The held-out validation error of each job over its last quarter.

    python -m mtpi.analysis.convergence analysis/results/generalization_mini [--tail 0.25]

Per training run below the folder (its ``metrics.jsonl``): the validation error the policy is
judged by — ``val/robot/track_px`` for a track policy, ``val/robot/action_pos_mm`` for an action
policy — at the start and the end of the last ``--tail`` of training, and its relative change
there. A run whose error still fell by more than ``--tol`` (default 10%) of its final value over
that stretch is ``still falling``: more steps would likely change the result.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from mtpi.core.commands import bad_input_exits, command_parser
from mtpi.training.loggers import read_metrics

METRICS = ("val/robot/track_px", "val/robot/action_pos_mm")  # tracks (px), actions (mm)
TAIL, TOL = 0.25, 0.10  # the stretch at the end of training, the relative fall that counts


def validation_curve(metrics_jsonl: Path) -> tuple[str, pd.Series] | None:
    """(metric, its values by step) of one run's log, or None if it never validated."""
    rows = read_metrics(metrics_jsonl)
    for metric in METRICS:
        points = {r["step"]: r[metric] for r in rows if metric in r}
        if points:
            return metric, pd.Series(points).sort_index()
    return None


def convergence_table(root: str | Path, tail: float = TAIL, tol: float = TOL) -> pd.DataFrame:
    """A row per training run below ``root``: ``run``, ``metric``, ``steps``, ``at_tail_start``
    (the value at the first validation of the last ``tail`` of training), ``final``,
    ``tail_change`` (relative, negative = still falling) and ``still_falling``."""
    rows = []
    for log in sorted(Path(root).rglob("metrics.jsonl")):
        found = validation_curve(log)
        if found is None:
            continue
        metric, curve = found
        last = curve.index[-1]
        start = curve[curve.index >= (1 - tail) * last].iloc[0]
        final = curve.iloc[-1]
        change = (final - start) / final if final else 0.0
        rows.append(
            {
                "run": str(log.parent.relative_to(root)),
                "metric": metric,
                "steps": int(last),
                "at_tail_start": float(start),
                "final": float(final),
                "tail_change": float(change),
                "still_falling": bool(change < -tol),
            }
        )
    if not rows:
        raise FileNotFoundError(f"no training log with validation metrics below {root}")
    return pd.DataFrame(rows)


def main(argv=None) -> None:
    p = command_parser(__doc__)
    p.add_argument("root", help="a sweep folder, a record or a training run")
    p.add_argument("--tail", type=float, default=TAIL, help="share of training at its end")
    p.add_argument("--tol", type=float, default=TOL, help="relative fall that counts")
    a = p.parse_args(argv)
    with bad_input_exits():
        table = convergence_table(a.root, a.tail, a.tol)
    print(table.round({"at_tail_start": 3, "final": 3, "tail_change": 3}).to_string(index=False))


if __name__ == "__main__":
    main()
