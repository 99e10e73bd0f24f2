# @package _global_
# ACT at the quickstart's budget (same stores, image size, 8000 steps of batch 32): the
# quickstart's conv encoder per camera (one more stride: 6 x 6 tokens per camera at 96 px), a
# 64-wide transformer; robot demos only.   python -m mtpi.run experiment=quickstart_act
# The quickstart's budget and sizes, the same for every method; its learning rate compared on the dev
# split (sweeps/act_lr_mini.yaml: 1e-4 did not separate from 1e-3, so the shared 1e-3 stays).
defaults:
  - cpu_budget
  - override /policy: act
  - override /encoder: small_cnn
data:
  human_demos: 0  # ACT learns from robot actions (in a sweep's human > 0 column: skipped)
policy:
  d_model: 64
  n_heads: 4
  dim_feedforward: 256
  n_encoder_layers: 2
  n_vae_layers: 2
  encoder:
    channels: [16, 32, 64, 64]
    out_dim: 64
