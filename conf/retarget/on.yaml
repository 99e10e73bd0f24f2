# @package retarget
# train the keypoint retargeter on human keypoints, freeze it, apply it to every conditioning input
enabled: true
model:
  _target_: mtpi.models.retargeter.KeypointRetargeter
  hidden: 128
  scale_px: 32.0
