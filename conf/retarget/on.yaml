# @package retarget
# train the keypoint retargeter on human keypoints, freeze it, apply it to every conditioning input
enabled: true
