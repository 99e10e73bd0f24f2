"""The track -> action conversion's knobs, as typed config (torch-free: ``mtpi.config`` and the
evaluation config import it)."""

from __future__ import annotations

from dataclasses import dataclass

ROTATION_MODES = ("full", "yaw", "upright", "none")


@dataclass
class ControlConfig:
    """Knobs of the track -> action conversion.

    Attributes:
        pos_scale: metres per unit of position action (robosuite BASIC OSC_POSE: 0.05).
        rot_scale: radians per unit of rotation action (BASIC OSC_POSE: 0.5).
        max_reproj_px: 3D points whose mean triangulation reprojection error exceeds this are
            outliers (dropped from the rigid fit).
        max_jump_px: a predicted point farther than this from the current keypoint of its view
            is an outlier observation (the official code's rule).
        max_residual_m: after a first rigid fit, the worst point of a step is dropped and the
            step refitted while its residual exceeds this (and > 3 points remain); None: off.
        action_horizon: track steps executed before predicting again.
        steps_per_track_step: control steps per predicted track step (10 fps tracks, 20 Hz).
        gain_pos, gain_rot: proportional gains on the position / orientation error (fraction of
            the error commanded per control step).
        lead_steps: the command aims at the target this many control steps beyond the next one.
            robosuite's OSC (kp 150, critically damped) needs a standing offset of about 3.3
            control steps of motion to keep moving, so a pure P command lags; aiming ahead
            supplies that offset (gain_pos * (1 + lead_steps) ~ 3.3 removes the steady lag).
            How the defaults (gain 1, lead 3) were chosen: docs/evaluation.md, "Control
            defaults".
        grasp_threshold: a view says "close" when its grasp prediction is above this.
        smooth_degree: if set, after the outlier gates each keypoint's triangulated 3D track
            is replaced by a least-squares polynomial of this degree in time and the steps are
            refitted: per-step prediction noise averages out, smooth motion is kept, a motion
            that stops inside the horizon is rounded a little (how the degree was chosen:
            docs/evaluation.md, "Control defaults"). None: off (the raw per-step fit).
        rotation: which part of each fitted rotation (of an action chunk: each predicted step's
            rotation) the targets keep. ``full``: all of it (the
            paper's 6-DoF recovery). ``yaw``: only the turn about the world vertical, nearest
            to the fit, for top-down tasks whose demonstrations never tilt the gripper, chained
            from the measured orientation (a tilt the arm took, from contact say, is kept);
            ``upright``: as ``yaw``, and each target's tilt from the orientation of the
            episode's first plan removed (the gripper returns to where it pointed at the
            start, keeping its turn about the vertical); ``none``: orientation held,
            translation only. Either way the translation is refitted so the
            kept rotation still carries the keypoints' centroid to its predicted place.
        max_reach_m: a plan one of whose step targets lies farther than this from the end
            effector's position when it was made is not followed: the arm holds its pose and
            gripper for that plan and plans again (``Plan.out_of_reach``); None: off. Built
            for plans no demonstration shows (on drawer_dev one aimed 70 cm off, under the
            table, where the demos' plans move at most 26 cm); measured there it did not remove
            that failure (docs/results/README.md, "The drawer's dev study"): no preset sets it.
        replan_at_grip_change: end a chunk (tracks or actions) just before the step where the plan would close or
            open the gripper (if that is not its first step), so the grasp / release is decided
            again from an image taken at the approach, not ``action_horizon`` steps earlier.
    """

    pos_scale: float = 0.05
    rot_scale: float = 0.5
    max_reproj_px: float = 10.0
    max_jump_px: float = 100.0
    max_residual_m: float | None = 0.02
    action_horizon: int = 8
    steps_per_track_step: int = 2
    gain_pos: float = 1.0
    gain_rot: float = 1.0
    lead_steps: int = 3
    grasp_threshold: float = 0.5
    smooth_degree: int | None = 4
    rotation: str = "full"
    replan_at_grip_change: bool = False
    max_reach_m: float | None = None

    def __post_init__(self):
        if self.rotation not in ROTATION_MODES:
            raise ValueError(
                f"rotation must be one of {', '.join(ROTATION_MODES)}, got {self.rotation!r}"
            )
        if self.pos_scale <= 0 or self.rot_scale <= 0:
            raise ValueError("pos_scale and rot_scale must be > 0")
        if self.action_horizon < 1 or self.steps_per_track_step < 1:
            raise ValueError("action_horizon and steps_per_track_step must be >= 1")
        if self.max_reach_m is not None and self.max_reach_m <= 0:
            raise ValueError(f"max_reach_m must be > 0 or null (off), got {self.max_reach_m}")
        if self.lead_steps < 0:
            raise ValueError("lead_steps must be >= 0")
        if self.gain_pos <= 0 or self.gain_rot <= 0:
            raise ValueError("gain_pos and gain_rot must be > 0")
