# @package _global_
# A tiny MT-π on the quickstart lift stores (bash .ci/run quickstart makes them): < 2 min on 2 CPU cores.
#   python -m mtpi.train experiment=smoke
defaults:
  - override /encoder: small_cnn
data:
  robot_path: data/quickstart/lift_robot
  human_path: data/quickstart/lift_human
  image_size: 64
  val_samples: 64
policy:
  feature_dim: 64
  num_inference_steps: 8
  prediction_type: sample  # x0 prediction: learns in CPU-sized budgets (epsilon barely moves in 1500 steps)
  encoder:
    channels: [16, 32, 64]
    out_dim: 64
  backbone:
    down_dims: [64, 128]
    diffusion_step_embed_dim: 64
retarget:
  epochs: 100
trainer:
  steps: 300
  batch_size: 32
  lr: 1e-3
  warmup_steps: 20
  val_every: 0
  ckpt_every: 100
  log_every: 25
