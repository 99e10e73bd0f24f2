# Ground-truth future tracks from a scripted demonstrator (proves geometry + control).
_target_: mtpi.policies.oracle.OraclePolicy
horizon: 16
steps_per_track_step: ${control.steps_per_track_step}  # one source of truth
noise_px: 0.0
seed: 0
style: robot  # the demonstrator execution replayed: robot | matched | natural (conf/style/)
source: robot  # whose demonstration: robot | human (the hand's, on the robot's keypoints) | human_at_contact
