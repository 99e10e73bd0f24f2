"""The one-line account of an evaluation that ``mtpi.eval`` prints and reports repeat."""

from __future__ import annotations

import numpy as np
from scipy.stats import binomtest

LEVEL = 0.95  # of every interval mtpi reports


def wilson_interval(successes: int, n: int) -> tuple[float, float]:
    """95% Wilson score interval of a success rate, as fractions."""
    ci = binomtest(int(successes), int(n)).proportion_ci(LEVEL, method="wilson")
    return float(ci.low), float(ci.high)


def summary(task: str, metrics: dict) -> str:
    """Success with its 95% interval, the failures by outcome, the time per control cycle."""
    n = metrics["num_episodes"]
    k = sum(e["success"] for e in metrics["episodes"])
    lo, hi = wilson_interval(k, n)
    failures = ", ".join(f"{o} {c}" for o, c in metrics["outcomes"].items() if c and o != "success")
    closes = [e for e in metrics["episodes"] if "first_close_xy_cm" in e]
    grasp = (
        f"; gripper first closed {np.median([e['first_close_xy_cm'] for e in closes]):.1f} cm beside, "
        f"{np.median([e['first_close_z_cm'] for e in closes]):+.1f} cm above the item's centre "
        f"(medians of {len(closes)})"
        if closes
        else ""
    )
    t = metrics["timing_ms_per_cycle"]
    held = sum(  # every plan of the episode held by the track gates: the arm was never moved
        e.get("plans_all_held", 0) == e["cycles"] > 0 for e in metrics["episodes"]
    )
    gated = f", {held} never moved: the track gates held every plan" if held else ""
    return (
        f"{task}: success {100 * k / n:.0f}% ({k}/{n}, 95% CI {100 * lo:.0f}-{100 * hi:.0f}%); "
        f"failures: {failures or 'none'} ({metrics['stuck_at_end']} stuck at the end{gated}){grasp}; "
        f"per cycle render {t['render']:.1f} ms, policy {t['policy']:.1f} ms, "
        f"geometry {t['geometry']:.2f} ms"
    )
