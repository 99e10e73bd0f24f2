# Human-like execution: the hand enters from its own pose, faster, min-jerk segments of random
# duration, perturbed via-points and yaw, faster pushes. What a user with real human video faces;
# the human default.
name: natural
speed: 0.40
speed_jitter: 0.3
via_noise: 0.02
yaw_noise: 0.12
min_jerk: true
push_speed_scale: 1.5
push_height: 0.035  # low on the door: curled fingertips below the table top, palm on the door
start_at_robot_rest: false  # enters where a person's hand would, not where the gripper rests
follow_tau: 0.0  # the hand reaches each (min-jerk) target in its step
hand_anchor: wrist  # the paper's (HaMeR's wrist keypoint)
