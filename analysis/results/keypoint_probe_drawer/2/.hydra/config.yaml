task:
  name: drawer
  direction: both
  max_steps: 400
policy:
  backbone:
    _target_: mtpi.models.backbones.ConditionalUnet1D
    _partial_: true
    down_dims:
    - 64
    - 128
    kernel_size: 5
    n_groups: 8
    diffusion_step_embed_dim: 64
  _target_: mtpi.policies.mtpi.MTPiPolicy
  horizon: ${data.horizon}
  image_size: ${data.image_size}
  feature_dim: 64
  num_train_timesteps: 100
  num_inference_steps: 8
  prediction_type: sample
  feature_norm: false
  kl_weight: ${loss.kl_weight}
  da_weight: ${loss.da_weight}
  kl_statistic: ${loss.kl_statistic}
  kl_noise_floor: ${loss.kl_noise_floor}
  kl_warmup: ${loss.kl_warmup}
  encoder:
    _target_: mtpi.models.encoders.small_cnn
    channels:
    - 16
    - 32
    - 64
    out_dim: 64
data:
  robot_path: /work/main/data/cache/drawer/robot_27x_seed0_3db460c8
  human_path: /work/main/data/probe/drawer_human_palm
  robot_demos: 17
  human_demos: 92
  human_fraction: 0.5
  val_demos: 10
  val_samples: 512
  image_size: 96
  horizon: 16
  mask_embodiment: false
  fill_gaps: 0
  augment:
    enabled: true
    brightness: 0.2
    contrast: 0.2
    noise_std: 0.02
    shift_px: 0
retarget:
  enabled: true
  model:
    _target_: mtpi.models.retargeter.KeypointRetargeter
    hidden: 128
    scale_px: 32.0
  noise_px: 8.0
  epochs: 100
  batch_size: 64
  lr: 0.001
  val_fraction: 0.1
loss:
  kl_weight: 0.0
  da_weight: 0.0
  kl_statistic: pooled
  kl_noise_floor: true
  kl_warmup: 0.0
trainer:
  steps: 1
  batch_size: 32
  lr: 0.001
  weight_decay: 1.0e-06
  warmup_steps: 1
  grad_clip: 5.0
  ema_power: 0.75
  ema_max_decay: 0.9999
  log_every: 50
  val_every: 0
  ckpt_every: 500
  num_workers: 0
  prefetch: null
  device: auto
  progress: false
  probe_grads: true
  alarm_low: 0.05
  alarm_high: 20.0
logger:
  name: jsonl
  project: mtpi
  entity: null
  mode: offline
  run_name: null
  group: null
  tags: []
out: ${hydra:runtime.output_dir}
seed: 0
resume: false
overwrite: false
