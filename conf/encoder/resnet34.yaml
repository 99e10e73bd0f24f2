# @package policy.encoder
_target_: mtpi.models.encoders.resnet34
weights_path: null
