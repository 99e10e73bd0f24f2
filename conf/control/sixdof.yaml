# The paper's action inference: the full rigid motion (6-DoF) of the keypoints, chunks of
# action_horizon track steps. Every knob and its measured default: mtpi/control/tracks_to_actions.py
# (ControlConfig).
rotation: full
replan_at_grip_change: false
