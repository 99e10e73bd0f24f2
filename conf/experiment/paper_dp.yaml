# @package _global_
# Diffusion Policy at the paper's sizes (conf/policy/dp.yaml), on the robot demos; a GPU.
# The paper's sizes, not tuned on any split.
defaults:
  - override /policy: dp
data:
  human_demos: 0  # DP learns from robot actions (in a sweep's human > 0 column: skipped)
