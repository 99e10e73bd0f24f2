# @package _global_
# The README's first command: collect a small dataset of the task (lift unless task=...), train a
# CPU-sized MT-π, evaluate it in closed loop, write a report. (Its wall time from a clean clone
# with this preset, U-Net [32, 64] at 5000 steps, is not measured yet; with [64, 128] at 8000
# steps training alone took 1045-1109 s on a 2-core AMD EPYC.)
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
    # [64, 128] before issue 23: the U-Net is half of a step; [32, 64] at 5000 steps cost 912
    # core-s per serve cell (10 robot + 50 human, one core) for 68% of 50 dev scenes, where
    # [64, 128] at 8000 steps cost 2653 (two cores) for 64% (analysis/results/bench_cell)
    down_dims: [32, 64]
    diffusion_step_embed_dim: 64
trainer:
  steps: 5000  # cpu_budget's 8000 for DP and ACT
