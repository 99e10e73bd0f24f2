task:
  name: drawer
  direction: right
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
  robot_path: ${mtpi.store:collect.robot}
  human_path: ${mtpi.store:collect.human}
  robot_demos: null
  human_demos: 100
  human_fraction: 0.5
  val_demos: 2
  val_samples: 128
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
  steps: 8000
  batch_size: 32
  lr: 0.001
  weight_decay: 1.0e-06
  warmup_steps: 100
  grad_clip: 5.0
  ema_power: 0.75
  ema_max_decay: 0.9999
  log_every: 50
  val_every: 1000
  ckpt_every: 500
  keep_every: 0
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
  run_name: ${hydra:job.override_dirname}
  group: ${hydra:job.config_name}
  tags: ${hydra:overrides.task}
out: ${hydra:runtime.output_dir}
seed: 9
resume: true
overwrite: false
collect:
  robot:
    task:
      name: ${task.name}
      direction: ${task.direction}
      max_steps: ${task.max_steps}
    embodiment:
      name: robot
      style:
        name: robot
        speed: 0.16
        speed_jitter: 0.0
        via_noise: 0.0
        yaw_noise: 0.0
        min_jerk: false
        push_speed_scale: 1.0
        push_height: null
        start_at_robot_rest: true
        follow_tau: 0.16
        hand_anchor: wrist
      tracker: null
      grasp_label:
        radius_px: 6.0
        consecutive: 3
        other_tips:
        - 8
        - 12
        - 16
        - 20
        prehensile_only: true
      hand_anchor: wrist
    record:
      frame_skip: 2
      hold_frames: 3
      camera:
        width: 128
        height: 128
        wrist: true
        viewpoint_jitter: false
        eye_jitter_m: 0.06
        target_jitter_m: 0.03
        shadows: true
    out: ${data.robot_path}
    num_episodes: ${mtpi.with_val:25}
    seed: ${seed}
    workers: 2
    max_retries: 5
    progress: ${progress}
  human:
    task:
      name: ${task.name}
      direction: both
      max_steps: ${task.max_steps}
    embodiment:
      name: human
      style:
        name: matched
        speed: 0.16
        speed_jitter: 0.0
        via_noise: 0.0
        yaw_noise: 0.0
        min_jerk: false
        push_speed_scale: 1.0
        push_height: null
        start_at_robot_rest: true
        follow_tau: 0.16
        hand_anchor: palm
      tracker:
        noise_px: 0.8
        jitter_px: 1.0
        jitter_corr: 0.85
        drop_prob: 0.02
        drop_len: 3
      grasp_label:
        radius_px: 6.0
        consecutive: 3
        other_tips:
        - 8
        - 12
        - 16
        - 20
        prehensile_only: true
      hand_anchor: ${.style.hand_anchor}
    record:
      frame_skip: ${collect.robot.record.frame_skip}
      hold_frames: 3
      camera:
        width: ${collect.robot.record.camera.width}
        height: ${collect.robot.record.camera.height}
        wrist: true
        viewpoint_jitter: false
        eye_jitter_m: 0.06
        target_jitter_m: 0.03
        shadows: ${collect.robot.record.camera.shadows}
    out: ${data.human_path}
    num_episodes: ${mtpi.with_val:100}
    seed: ${collect.robot.seed}
    workers: ${collect.robot.workers}
    max_retries: ${collect.robot.max_retries}
    progress: ${progress}
evaluate:
  task:
    name: ${task.name}
    direction: alternate
    max_steps: ${task.max_steps}
  policy: null
  checkpoint: null
  control:
    pos_scale: 0.05
    rot_scale: 0.5
    max_reproj_px: 10.0
    max_jump_px: 100.0
    max_residual_m: 0.02
    action_horizon: 8
    steps_per_track_step: 2
    gain_pos: 1.0
    gain_rot: 1.0
    lead_steps: 3
    grasp_threshold: 0.5
    smooth_degree: 4
    rotation: yaw
    replan_at_grip_change: true
    max_reach_m: null
  camera:
    width: ${collect.robot.record.camera.width}
    height: ${collect.robot.record.camera.height}
    wrist: true
    viewpoint_jitter: false
    eye_jitter_m: 0.06
    target_jitter_m: 0.03
    shadows: ${collect.robot.record.camera.shadows}
  perturb:
    camera_eye_m: 0.0
    camera_target_m: 0.0
    light: 0.0
    appearance: 0.0
  num_episodes: 100
  episodes: null
  seed: 2
  split: final
  protocol: drawer_fresh
  workers: 2
  video: false
  resume: false
  mask_embodiment: null
  max_steps: null
  stop_still_s: 5.0
  trace: false
  progress: ${progress}
cache_dir: data/cache
progress: false
