# @package policy.backbone
# time-series diffusion transformer (condition tokens attended by cross-attention)
_target_: mtpi.models.backbones.TransformerDenoiser
_partial_: true
horizon: ${data.horizon}
d_model: 256
n_layers: 4
n_heads: 4
dropout: 0.0
