# Diffusion Policy (Chi et al.): an encoder per camera (two views + wrist), 2 observations with
# proprioception, a U-Net denoising 16 end-effector actions, 8 executed. Paper sizes (GPU): every
# setting and its default is DiffusionPolicyConfig's (mtpi/policies/diffusion_policy/config.py);
# here only what differs. experiment=quickstart_dp is the CPU preset. Learns from robot demos only
# (data.human_demos=0).
defaults:
  - /policy_schema@_here_: dp
  - override /retarget@_global_.retarget: "off"  # no keypoints to retarget
  - _self_
_target_: mtpi.policies.diffusion_policy.DiffusionPolicy
horizon: ${data.horizon}
image_size: ${data.image_size}
encoder:  # the encoder group's choice, built once per camera
  _partial_: true
  pool: spatial_softmax  # robomimic / DP: ResNet-18 + GroupNorm + spatial softmax
