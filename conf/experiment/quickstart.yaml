# @package _global_
# The README's first command: collect a small dataset of the task (lift unless task=...), train a
# CPU-sized MT-π, evaluate it in closed loop, write a report. (On a 2-core AMD EPYC, AVX2, training
# alone took 1045-1109 s.)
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
    # [32, 64] at 5000 steps (issue 23) cost 0.60 of these core-s per serve cell but 70% of 50
    # dev scenes at 25 robot + 100 human (2 seeds) against 85% (analysis/results/bench_cell)
    down_dims: [64, 128]
    diffusion_step_embed_dim: 64
