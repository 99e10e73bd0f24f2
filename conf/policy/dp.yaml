# Diffusion Policy (Chi et al.): an encoder per camera (two views + wrist), 2 observations with
# proprioception, a U-Net denoising 16 end-effector actions, 8 executed. Paper sizes here (GPU);
# experiment=quickstart_dp is the CPU preset. Learns from robot demos only (data.human_demos=0).
defaults:
  - override /retarget@_global_.retarget: "off"  # no keypoints to retarget
_target_: mtpi.policies.diffusion_policy.DiffusionPolicy
cameras: [cam_left, cam_right, cam_wrist]
obs_horizon: 2
horizon: ${data.horizon}
n_action_steps: 8
image_size: ${data.image_size}
num_train_timesteps: 100
num_inference_steps: 16
prediction_type: epsilon
encoder:  # the encoder group's choice, built once per camera
  _partial_: true
  pool: spatial_softmax  # robomimic / DP: ResNet-18 + GroupNorm + spatial softmax
