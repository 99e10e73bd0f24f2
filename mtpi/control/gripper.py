"""Gripper command from the grasp predictions of several views (the official MT-pi vote).

Each view's policy predicts a grasp probability per future step. The views are combined with
hysteresis, as in the authors' code: an **open** gripper closes only when *all* views say close;
a **closed** gripper stays closed while *any* view says close. So one view alone can neither start
a grasp nor drop the object, which filters single-view flicker on both edges.

Robot command convention (robosuite Panda ``GRIP``): +1 close, -1 open.
"""

from __future__ import annotations

import numpy as np

__all__ = ["GRIP_CLOSE", "GRIP_OPEN", "grip_command", "vote_gripper"]

GRIP_CLOSE = 1.0
GRIP_OPEN = -1.0


def vote_gripper(grasp, currently_closed: bool, threshold: float = 0.5) -> np.ndarray:
    """Closed/open state for each future step from the per-view grasp predictions.

    Args:
        grasp: (V, H) grasp predictions in [0, 1] of V views for H future steps; a view says
            "close" at a step when its value is > ``threshold``. NaN means that view has no
            prediction at that step and does not vote (if no view votes, the state is held).
        currently_closed: the gripper state before the first predicted step.
        threshold: decision threshold on the grasp prediction.

    Returns:
        (H,) bool, True = closed. The state propagates step by step: open -> closed needs
        every voting view to say close; closed -> open needs every voting view to say open.
    """
    g = np.asarray(grasp, dtype=np.float64)
    if g.ndim == 1:  # a single view
        g = g[None]
    if g.ndim != 2:
        raise ValueError(f"grasp must have shape (V, H), got {g.shape}")
    voting = np.isfinite(g)
    says_close = voting & (g > threshold)
    n_vote = voting.sum(axis=0)
    all_close = (n_vote > 0) & (says_close.sum(axis=0) == n_vote)
    any_close = says_close.any(axis=0)
    state = bool(currently_closed)
    out = np.empty(g.shape[1], dtype=bool)
    for h in range(g.shape[1]):  # H is small (16); the hysteresis is inherently sequential
        if n_vote[h]:
            state = bool(any_close[h]) if state else bool(all_close[h])
        out[h] = state
    return out


def grip_command(closed) -> np.ndarray:
    """Bool closed state(s) -> robosuite grip action(s): +1 close, -1 open."""
    return np.where(np.asarray(closed, dtype=bool), GRIP_CLOSE, GRIP_OPEN)
