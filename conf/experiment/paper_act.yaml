# @package _global_
# ACT at the paper's sizes (conf/policy/act.yaml), on the robot demos; a GPU.
# The paper's sizes, not tuned on any split.
defaults:
  - override /policy: act
data:
  human_demos: 0  # ACT learns from robot actions (in a sweep's human > 0 column: skipped)
