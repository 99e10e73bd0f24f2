# @package _global_
# What every CPU-sized preset shares (quickstart, quickstart_dp, quickstart_act): the quickstart
# stores of the task, 96 px images, 8000 steps of batch 32 on 2 cores. Not a preset on its own
# (the model stays paper-sized): use one of those three. Its image size and step count were
# chosen on the dev split's scenes (evaluate.split=dev: the scenes of every record before the
# split existed); tables report the test split.
data:
  robot_path: data/quickstart/${task.name}_robot
  human_path: data/quickstart/${task.name}_human
  image_size: 96  # chosen on dev over 64 px (lift)
  val_samples: 128
retarget:
  epochs: 100
trainer:
  steps: 8000  # chosen on dev over 4000 (serve, control=topdown)
  batch_size: 32
  lr: 1e-3
  warmup_steps: 100
  val_every: 1000
  ckpt_every: 500
  log_every: 50
