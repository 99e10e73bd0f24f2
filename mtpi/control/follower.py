"""Executing a plan: the targets of H predicted steps (``Plan``, made by a planner from tracks
or from an action chunk), followed one control step at a time with the same proportional
OSC_POSE command and gripper, whichever planner made them."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from mtpi.control.config import ControlConfig
from mtpi.control.geometry import _pose_action, interpolate_targets, upright
from mtpi.control.gripper import grip_command


@dataclass
class Plan:
    """What a controller's ``plan`` computed for H predicted steps (K keypoints): the targets
    it executes, and for tracks the geometry they came from (None for an action chunk)."""

    target_pos: np.ndarray  # (H, 3) EE targets, world
    target_R: np.ndarray  # (H, 3, 3)
    closed: np.ndarray  # (H,) gripper state per step
    ctrl_pos: np.ndarray  # (H * s + 1, 3) per-control-step targets (0 = start pose)
    ctrl_R: np.ndarray  # (H * s + 1, 3, 3)
    held: np.ndarray  # (H,) steps that held the previous transform (an action chunk: none)
    timings: dict[str, float] = field(default_factory=dict)
    current_3d: np.ndarray | None = None  # (K, 3) triangulated current keypoints [m]
    points_3d: np.ndarray | None = None  # (H, K, 3) triangulated predictions [m]
    reproj_err: np.ndarray | None = None  # (H, K) [px]
    used: np.ndarray | None = None  # (H, K) points the rigid fits used
    R: np.ndarray | None = None  # (H, 3, 3) current -> step transforms
    t: np.ndarray | None = None  # (H, 3)
    out_of_reach: bool = False  # a target beyond ``max_reach_m``: held at the start pose


class Follower:
    """Follows the last plan: ``act`` until ``done``; the gripper state carries over between
    plans. A planner (``TrackController``, ``ActionController``) adds ``plan(...)``, which ends
    in ``_start``."""

    def __init__(self, config: ControlConfig | None = None, gripper_closed: bool = False):
        self.config = config or ControlConfig()
        self.gripper_closed = bool(gripper_closed)
        self.last_plan: Plan | None = None
        self.timings: dict[str, float] = {}
        self._i = 0
        self._closed_at_plan = self.gripper_closed
        self._reference_R: np.ndarray | None = None  # the first plan's orientation (upright)

    def reset(self, gripper_closed: bool = False) -> None:
        self.gripper_closed = bool(gripper_closed)
        self.last_plan = None
        self.timings = {}
        self._i = 0
        self._reference_R = None

    @property
    def n_steps(self) -> int:
        """Control steps of this plan: action_horizon * steps_per_track_step (capped by H), or
        up to the first gripper change (``replan_at_grip_change``)."""
        if self.last_plan is None:
            return 0
        k = min(self.config.action_horizon, len(self.last_plan.target_pos))
        return self._until_grip_change(k) * self.config.steps_per_track_step

    def _until_grip_change(self, k: int) -> int:
        """Of the plan's first k steps, those before its first gripper change
        (``replan_at_grip_change``; a change at step 0 is kept)."""
        if self.config.replan_at_grip_change:
            change = np.flatnonzero(self.last_plan.closed[:k] != self._closed_at_plan)
            if change.size and change[0] > 0:
                return int(change[0])
        return k

    @property
    def step(self) -> int:
        """Control steps executed since the last plan."""
        return self._i

    @property
    def done(self) -> bool:
        """True once action_horizon track steps have been executed (time to plan again)."""
        return self._i >= self.n_steps

    def _start(self, ee_pos, ee_R, tp, tR, closed, held, t0, times, **geometry) -> Plan:
        """Interpolate the per-control-step targets of step targets ``tp`` (H, 3), ``tR``
        (H, 3, 3), keep them as ``last_plan`` and start executing it from its first step;
        ``rotation=upright``: the targets' tilt from the episode's first orientation removed;
        a target beyond ``max_reach_m``: every step holds the start pose and the gripper."""
        reach = self.config.max_reach_m
        out_of_reach = reach is not None and bool(
            (np.linalg.norm(np.asarray(tp) - np.asarray(ee_pos), axis=-1) > reach).any()
        )
        if out_of_reach:
            n = len(tp)
            tp = np.repeat(np.asarray(ee_pos, dtype=np.float64)[None], n, axis=0)
            tR = np.repeat(np.asarray(ee_R, dtype=np.float64)[None], n, axis=0)
            closed = np.full(n, self.gripper_closed)
        elif self.config.rotation == "upright":
            if self._reference_R is None:
                self._reference_R = np.asarray(ee_R, dtype=np.float64).copy()
            tR = upright(tR, self._reference_R)
        cpos, cR = interpolate_targets(ee_pos, ee_R, tp, tR, self.config.steps_per_track_step)
        self.timings = {**times, "total": time.perf_counter() - t0}
        self.last_plan = Plan(
            target_pos=tp,
            target_R=tR,
            closed=closed,
            ctrl_pos=cpos,
            ctrl_R=cR,
            held=held,
            timings=dict(self.timings),
            out_of_reach=out_of_reach,
            **geometry,
        )
        self._closed_at_plan = self.gripper_closed
        self._i = 0
        return self.last_plan

    def act(self, ee_pos, ee_R) -> np.ndarray:
        """(7,) OSC_POSE delta action for the current control step, then advance one step.

        Aims at the target of control step ``step + 1 + lead_steps`` (the last predicted step
        once past it); may be called after ``done`` (keeps following / holding the targets).
        """
        if self.last_plan is None:
            raise RuntimeError("TrackController.act called before plan")
        cfg, p = self.config, self.last_plan
        last = len(p.ctrl_pos) - 1
        c = min(self._i + 1 + cfg.lead_steps, last)
        a = np.empty(7)
        pos, R = np.asarray(ee_pos, dtype=np.float64), np.asarray(ee_R, dtype=np.float64)
        a[:6] = _pose_action(p.ctrl_pos[c], p.ctrl_R[c], pos, R, cfg.gain_pos, cfg.gain_rot, cfg)
        k = min(self._i // cfg.steps_per_track_step, len(p.closed) - 1)
        self.gripper_closed = bool(p.closed[k])
        a[6] = grip_command(self.gripper_closed)
        self._i += 1
        return a
