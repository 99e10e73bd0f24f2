# Panda with its parallel gripper under OSC_POSE delta control; keypoints from forward kinematics.
defaults:
  - /style@style: robot
  - _self_

name: robot
