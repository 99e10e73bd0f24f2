# MT-π: image + current keypoints -> future keypoint offsets + grasp (diffusion over H steps).
# Encoder and backbone come from their own groups (encoder=..., backbone=...). Every setting and
# its default is MTPiConfig's (mtpi/policies/mtpi/config.py); here only what the run gives it.
defaults:
  - /policy_schema@_here_: mtpi
  - _self_
_target_: mtpi.policies.mtpi.MTPiPolicy
horizon: ${data.horizon}
image_size: ${data.image_size}
kl_weight: ${loss.kl_weight}
da_weight: ${loss.da_weight}
kl_statistic: ${loss.kl_statistic}
kl_noise_floor: ${loss.kl_noise_floor}
kl_warmup: ${loss.kl_warmup}
