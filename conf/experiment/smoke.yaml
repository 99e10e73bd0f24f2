# @package _global_
# A tiny MT-π: the quickstart preset at 64 px for 300 steps, < 1 min of training on 2 CPU cores, on
# the quickstart stores of the task (bash .ci/run quickstart makes the lift ones).
#   python -m mtpi.train experiment=smoke
# A pipeline check, not tuned (nor meant to succeed).
defaults:
  - quickstart
data:
  image_size: 64
  val_samples: 64
trainer:
  steps: 300
  warmup_steps: 20
  val_every: 0
  ckpt_every: 100
  log_every: 25
