# @package policy.encoder
# a few strided conv layers: sized for CPU runs
_target_: mtpi.models.encoders.small_cnn
channels: [32, 64, 128, 128]
out_dim: 128
