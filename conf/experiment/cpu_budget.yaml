# @package _global_
# What every CPU-sized preset shares (quickstart, quickstart_dp, quickstart_act): the quickstart
# stores of the task, 96 px images, 8000 steps of batch 32 on 2 cores. Not a preset on its own
# (the model stays paper-sized): use one of those three.
data:
  robot_path: data/quickstart/${task.name}_robot
  human_path: data/quickstart/${task.name}_human
  image_size: 96  # lift, 50 test scenes: 92% (46/50); 64 px gave 78% (39/50) in an earlier version
  val_samples: 128
retarget:
  epochs: 100
trainer:
  steps: 8000  # serve, 50 scenes (control=topdown): 72% at 4000 steps -> 96% at 8000
  batch_size: 32
  lr: 1e-3
  warmup_steps: 100
  val_every: 1000
  ckpt_every: 500
  log_every: 50
