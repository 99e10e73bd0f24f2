# For tasks whose demonstrations keep the gripper vertical (lift, serve and drawer here): keep only
# the turn about the vertical of each fitted motion, and plan again before closing / opening the
# gripper. Serve, quickstart checkpoint, 50 test scenes: sixdof 54% -> rotation=yaw 62% -> both 72%;
# the oracle at 2 px of track noise: 68% -> 100% (README, "Serve").
rotation: yaw
replan_at_grip_change: true
