task:
  name: drawer
  direction: alternate
  max_steps: 400
policy: null
checkpoint: /work/reach/reach_0.3/ckpt/palm_s4.safetensors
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
  max_reach_m: 0.3
camera:
  width: 128
  height: 128
  wrist: true
  viewpoint_jitter: false
  eye_jitter_m: 0.06
  target_jitter_m: 0.03
  shadows: true
perturb:
  camera_eye_m: 0.0
  camera_target_m: 0.0
  light: 0.0
  appearance: 0.0
num_episodes: 40
episodes: null
seed: 0
split: dev
protocol: null
workers: 1
video: false
resume: false
mask_embodiment: null
max_steps: null
stop_still_s: 5.0
trace: true
progress: true
