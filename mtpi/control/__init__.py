"""mtpi.control: predicted 2D motion tracks (or end-effector action chunks) -> robot actions.

Triangulate the tracks of two calibrated views, fit one rigid transform per future step, move the
end-effector pose by it and track the result with robosuite OSC_POSE delta actions; combine the
views' grasp predictions with the official hysteresis vote. See ``tracks_to_actions``;
``actions`` executes the action chunks of the baselines with the same low-level control.
"""

from mtpi.core.lazy import lazy_exports

# name -> the module that defines it, imported on first use (so ``mtpi.control.config``, which
# the torch-free configs import, does not pull in the controllers)
_EXPORTS = {
    "ActionController": "actions",
    "chain_deltas": "actions",
    "GRIP_CLOSE": "gripper",
    "GRIP_OPEN": "gripper",
    "grip_command": "gripper",
    "vote_gripper": "gripper",
    "ControlConfig": "config",
    "Follower": "follower",
    "Plan": "follower",
    "TrackController": "tracks_to_actions",
    "ee_targets": "geometry",
    "fit_step_transforms": "geometry",
    "interpolate_targets": "geometry",
    "projection_matrices": "geometry",
    "triangulate_tracks": "geometry",
}
__all__ = list(_EXPORTS)

__getattr__ = lazy_exports(__name__, _EXPORTS)
