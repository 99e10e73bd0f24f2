# @package policy.encoder
# torchvision ResNet-18, BatchNorm -> GroupNorm; from scratch unless weights_path names a local file
_target_: mtpi.models.encoders.resnet18
weights_path: null
