# Panda with its parallel gripper under OSC_POSE delta control; keypoints from forward kinematics.
name: robot
