# Both calibrated cameras moved per test scene (eye up to 5 cm per axis, look-at point up to 3 cm),
# and re-calibrated: the policy's keypoints and the controller use the moved cameras.
defaults:
  - none
camera_eye_m: 0.05
camera_target_m: 0.03
