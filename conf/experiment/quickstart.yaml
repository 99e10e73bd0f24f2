# @package _global_
# The README's first command: collect a small dataset of the task (lift unless task=...), train a
# CPU-sized MT-π, evaluate it in closed loop, write a report. ~10 minutes on 2 CPU cores (training
# ~7.5-8 of them: 442-472 s measured).
#   python -m mtpi.run experiment=quickstart [task=serve|drawer]
#   python -m mtpi.train experiment=quickstart     (the same training alone, on existing data)
# What mtpi.run collects and evaluates (25 robot + 100 human demos, 20 test scenes, 2 workers) are
# the defaults of collect.* and evaluate.* in conf/run.yaml.
defaults:
  - override /encoder: small_cnn
data:
  robot_path: data/quickstart/${task.name}_robot
  human_path: data/quickstart/${task.name}_human
  image_size: 96  # lift, 50 test scenes: 92% (46/50); 64 px gave 78% (39/50) in an earlier version
  val_samples: 128
policy:
  feature_dim: 64
  num_inference_steps: 8
  prediction_type: sample  # x0 prediction: learns in CPU-sized budgets (epsilon barely moves)
  encoder:
    channels: [16, 32, 64]
    out_dim: 64
  backbone:
    down_dims: [64, 128]
    diffusion_step_embed_dim: 64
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
