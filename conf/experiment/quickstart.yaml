# @package _global_
# The README's first command: collect a small dataset of the task (lift unless task=...), train a
# CPU-sized MT-π, evaluate it in closed loop, write a report. Sizes chosen on the dev split
# (evaluate.split=dev); evaluate.split=test gives the held-out scenes.
#   python -m mtpi.run experiment=quickstart [task=serve|drawer]
#   python -m mtpi.train experiment=quickstart     (the same training alone, on existing data)
# What mtpi.run collects and evaluates (25 robot + 100 human demos, 20 test scenes, 2 workers) are
# the defaults of collect.* and evaluate.* in conf/run.yaml. The baselines at the same budget:
# experiment=quickstart_dp, experiment=quickstart_act.
defaults:
  - cpu_budget
  - override /encoder: small_cnn
policy:
  feature_dim: 64
  num_inference_steps: 8
  prediction_type: sample  # x0 prediction: learns in CPU-sized budgets (epsilon barely moves)
  encoder:
    channels: [16, 32, 64]
    out_dim: 64
  backbone:
    # chosen on dev over [32, 64] at 5000 steps, cheaper but less successful
    # (analysis/results/bench_cell/2026-12-17_serve_r25_h100_unet32_5000_vs_0102532)
    down_dims: [64, 128]
    diffusion_step_embed_dim: 64
