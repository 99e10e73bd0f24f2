# @package _global_
# Diffusion Policy at the quickstart's budget (same stores, image size, 8000 steps of batch 32):
# the quickstart's encoder per camera (two views + wrist), its U-Net, x0 prediction; robot demos
# only.   python -m mtpi.run experiment=quickstart_dp [task=serve]
# Not tuned on any split: the quickstart's budget and sizes, the same for every method.
defaults:
  - cpu_budget
  - override /policy: dp
  - override /encoder: small_cnn
data:
  human_demos: 0  # DP learns from robot actions (in a sweep's human > 0 column: skipped)
policy:
  num_inference_steps: 8
  prediction_type: sample
  encoder:
    channels: [16, 32, 64]
    out_dim: 64
  backbone:
    down_dims: [64, 128]
    diffusion_step_embed_dim: 64
