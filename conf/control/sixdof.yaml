# The paper's action inference: the full rigid motion (6-DoF) of the keypoints, chunks of
# action_horizon track steps. Every knob and its default: mtpi/control/config.py
# (ControlConfig).
rotation: full
replan_at_grip_change: false
