# For tasks whose demonstrations keep the gripper vertical (lift, serve and drawer here): keep only
# the turn about the vertical of each step's rotation (a fitted track motion, or a predicted action
# step), and plan again before closing / opening the gripper. The same prior for every method
# (tracks and action chunks alike); chosen on the dev split (serve, the oracle and MT-π).
rotation: yaw
replan_at_grip_change: true
