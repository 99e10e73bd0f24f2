# Ground-truth future tracks from a scripted demonstrator (proves geometry + control). Every
# setting and its default is OracleConfig's (mtpi/policies/oracle/config.py): policy.noise_px=2,
# policy.style=matched, policy.source=human, ...
defaults:
  - /policy_schema@_here_: oracle
  - _self_
_target_: mtpi.policies.oracle.OraclePolicy
steps_per_track_step: ${control.steps_per_track_step}  # one source of truth
