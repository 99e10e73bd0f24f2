# MT-π: image + current keypoints -> future keypoint offsets + grasp (diffusion over H steps).
# Encoder and backbone come from their own groups (encoder=..., backbone=...).
_target_: mtpi.policies.mtpi.MTPiPolicy
horizon: ${data.horizon}
# num_keypoints: K of the episode schema (mtpi.core.schema.NUM_KEYPOINTS)
image_size: ${data.image_size}
feature_dim: 256
num_train_timesteps: 100
num_inference_steps: 16
prediction_type: epsilon
feature_norm: false  # LayerNorm at the end of the feature head; true cost lift success (dev, kl and da)
kl_weight: ${loss.kl_weight}
da_weight: ${loss.da_weight}
kl_statistic: ${loss.kl_statistic}
kl_noise_floor: ${loss.kl_noise_floor}
kl_warmup: ${loss.kl_warmup}
