# The test scenes as in training (no perturbation).
camera_eye_m: 0.0
camera_target_m: 0.0
light: 0.0
appearance: 0.0
