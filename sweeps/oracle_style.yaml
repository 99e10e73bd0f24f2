# The oracle (ground-truth tracks, 0 px noise) replaying the scripted demonstrator in each
# execution style: its own (robot) and the hand's natural one (speed, jitter, via-point noise,
# min-jerk, push speed and drawer push height; the gripper's own contact). Can the robot follow
# tracks of a natural execution when they are predicted perfectly? 50 test scenes per job.
#   python -m mtpi.eval --config-dir sweeps --config-name oracle_style
#   python -m mtpi.analysis.report multirun/oracle_style
defaults:
  - eval
  - override policy: oracle
  - _self_

num_episodes: 50
split: test
progress: false

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/${hydra.job.config_name}
    subdir: ${hydra.job.override_dirname}
  sweeper:
    params:
      task: lift,serve,drawer
      policy.style: robot,natural
