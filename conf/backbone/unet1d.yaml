# @package policy.backbone
# Diffusion Policy's ConditionalUnet1D with FiLM conditioning (the paper's sizes)
_target_: mtpi.models.backbones.ConditionalUnet1D
_partial_: true
down_dims: [256, 512, 1024]
kernel_size: 5
n_groups: 8
diffusion_step_embed_dim: 256
