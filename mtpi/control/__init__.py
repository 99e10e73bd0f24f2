"""mtpi.control: predicted 2D motion tracks (or end-effector action chunks) -> robot actions.

Triangulate the tracks of two calibrated views, fit one rigid transform per future step, move the
end-effector pose by it and track the result with robosuite OSC_POSE delta actions; combine the
views' grasp predictions with the official hysteresis vote. See ``tracks_to_actions``;
``actions`` executes the action chunks of the baselines with the same low-level control.
"""

from mtpi.control.actions import ActionController, chain_deltas
from mtpi.control.gripper import GRIP_CLOSE, GRIP_OPEN, grip_command, vote_gripper
from mtpi.control.tracks_to_actions import (
    ControlConfig,
    Plan,
    TrackController,
    deltas_to_actions,
    ee_targets,
    fit_step_transforms,
    interpolate_targets,
    projection_matrices,
    triangulate_tracks,
)

__all__ = [
    "ActionController",
    "chain_deltas",
    "GRIP_CLOSE",
    "GRIP_OPEN",
    "ControlConfig",
    "Plan",
    "TrackController",
    "deltas_to_actions",
    "ee_targets",
    "fit_step_transforms",
    "grip_command",
    "interpolate_targets",
    "projection_matrices",
    "triangulate_tracks",
    "vote_gripper",
]
