# Ground-truth future tracks from the scripted robot demonstrator (proves geometry + control).
_target_: mtpi.policies.oracle.OraclePolicy
horizon: 16
steps_per_track_step: ${control.steps_per_track_step}  # one source of truth
noise_px: 0.0
seed: 0
style: robot  # the demonstrator execution replayed: robot | matched | natural (conf/style/)
