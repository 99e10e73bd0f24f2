"""Why a closed-loop episode ended where it did: the stage it reached, from the simulator's state.

One tracker per task (its environment's ``Outcome``, ``mtpi/sim/tasks/<name>/env.py``). The evaluator calls ``update(env, action)`` after every control step and
``result(env, success)`` once at the end; the result names one ``outcome`` from the tracker's
``OUTCOMES`` (ordered roughly by how far the episode got, ``success`` last) plus the facts the
outcome was decided from (centimetres), so a sweep's table can say *why* success is low.

Grasp facts are the simulator's ground truth (``env.in_contact``: both finger pads on the item,
or the hand's weld); heights are of the item's centre above where it rests on the table.
"""

from __future__ import annotations

from collections import deque

import numpy as np

LIFTED_M = 0.03  # an item held this far above its resting height counts as carried
CONTROL_HZ = 20  # control steps per second (the environments' control_freq)
STUCK_WINDOW_STEPS = 3 * CONTROL_HZ  # 3 s
STUCK_M = 0.01  # the grip site moved less than this over the window: stuck
# windows (s) whose first stillness after the arm first moved every episode records: the evidence
# for an early stop of a given window (a success that had such a stillness would have been lost)
STILL_WINDOWS_S = (3, 5, 8, 12)


class OutcomeTracker:
    """Base: whether the episode ended stuck (the arm still over its last 3 s) and how far the
    gripper tilted (its approach axis from where it pointed at the start; the demonstrators of
    every task keep it vertical, turning it only about that axis)."""

    OUTCOMES: tuple[str, ...] = ("success",)

    def __init__(self, stop_still_s: float = 0.0) -> None:
        kept = sorted({float(w) for w in (*STILL_WINDOWS_S, stop_still_s) if w > 0})
        self.windows = {w: round(w * CONTROL_HZ) for w in kept}  # seconds -> steps
        self.stop_s = float(stop_still_s)  # 0: never stop early
        self._eef = deque(maxlen=max(STUCK_WINDOW_STEPS, *self.windows.values()))
        self._start: np.ndarray | None = None
        self._axis0: np.ndarray | None = None
        self.max_tilt_deg = 0.0
        self.steps = 0
        # the first step at which the arm had stood still for a window (None: never), so the
        # evaluations tell whether a still arm ever goes on to succeed (an early stop's evidence)
        self.first_stuck_step: int | None = None
        # per window (s): the first step at which the arm, once it had moved STUCK_M from where it
        # started, had stood still that long (an arm still from the start is waiting, not stuck)
        self.first_still_step: dict[float, int | None] = dict.fromkeys(self.windows)
        self.moved = False

    def _still(self, steps: int = STUCK_WINDOW_STEPS, eef: np.ndarray | None = None) -> bool:
        """The grip site moved less than STUCK_M over the last ``steps`` (``eef``: the kept
        positions (N, 3) m, if already stacked)."""
        if len(self._eef) < steps:
            return False
        last = (np.asarray(self._eef) if eef is None else eef)[-steps:]
        return float(np.ptp(last, axis=0).max()) < STUCK_M

    @property
    def should_stop(self) -> bool:
        """The arm, having moved, stood still for the stop window (``stop_still_s``)."""
        return self.stop_s > 0 and self.first_still_step[self.stop_s] is not None

    def update(self, env, action: np.ndarray | None = None) -> None:
        """After a control step; ``action`` (7,) the robot command of that step (+1 = close)."""
        pos, R = env.eef_pose()
        self._eef.append(pos)
        self.steps += 1
        eef = np.asarray(self._eef)
        if self.first_stuck_step is None and self._still(eef=eef):
            self.first_stuck_step = self.steps
        if self._start is None:
            self._start = pos.copy()
        self.moved = self.moved or float(np.abs(pos - self._start).max()) >= STUCK_M
        if self.moved:
            for w, steps in self.windows.items():
                if self.first_still_step[w] is None and self._still(steps, eef):
                    self.first_still_step[w] = self.steps
        if self._axis0 is None:
            self._axis0 = R[:, 2]
        tilt = np.degrees(np.arccos(np.clip(R[:, 2] @ self._axis0, -1.0, 1.0)))
        self.max_tilt_deg = max(self.max_tilt_deg, float(tilt))

    def result(self, env, success: bool) -> dict:
        return {
            "outcome": "success" if success else self.failure(env),
            "stuck": bool(not success and self._still()),
            "first_stuck_step": self.first_stuck_step,
            "first_still_step": {f"{w:g}": s for w, s in self.first_still_step.items()},
            "max_tilt_deg": round(self.max_tilt_deg, 1),
        }

    def failure(self, env) -> str:
        raise NotImplementedError


class CarryTracker(OutcomeTracker):
    """Shared by lift and serve: grasp history of one item, heights above its table rest."""

    item = "item"

    def __init__(self, stop_still_s: float = 0.0) -> None:
        super().__init__(stop_still_s)
        self.ever_grasped = False
        self.max_carried_m = 0.0  # highest item height while grasped
        self.held = False
        self.release_pos: np.ndarray | None = None  # item position when the grasp was last lost
        self.first_close: np.ndarray | None = None  # grip site - item centre at the first close

    def height(self, env, pos: np.ndarray) -> float:
        return float(pos[2] - (env.table_offset[2] + env.half))

    def update(self, env, action: np.ndarray | None = None) -> None:
        super().update(env, action)
        held = env.in_contact()
        pos = env.body_pos(self.item)
        if self.first_close is None and action is not None and action[6] > 0:
            self.first_close = env.eef_pose()[0] - pos
        if held:
            self.ever_grasped = True
            self.max_carried_m = max(self.max_carried_m, self.height(env, pos))
        elif self.held:
            self.release_pos = pos
        self.held = held

    def result(self, env, success: bool) -> dict:
        r = super().result(env, success)
        r["max_carried_cm"] = round(100 * self.max_carried_m, 2)
        if self.first_close is not None:  # where the gripper first closed, from the item's centre
            r["first_close_xy_cm"] = round(100 * float(np.linalg.norm(self.first_close[:2])), 2)
            r["first_close_z_cm"] = round(100 * float(self.first_close[2]), 2)
        return r


def outcome_tracker(task: str, stop_still_s: float = 0.0) -> OutcomeTracker:
    """A new tracker of ``task``'s episodes (its environment's ``Outcome``)."""
    from mtpi.sim.tasks import env_class

    return env_class(task).Outcome(stop_still_s)


def outcome_counts(task: str, episodes: list[dict]) -> dict[str, int]:
    """{outcome: episodes}, in the tracker's order, zero counts included."""
    from mtpi.sim.tasks import env_class

    counts = {o: 0 for o in env_class(task).Outcome.OUTCOMES}
    for e in episodes:
        counts[e["outcome"]] += 1
    return counts
