# The control prior on the drawer (see control.yaml): generalization's checkpoints, MT-π with 100
# human demos and without, DP, ACT (seed 0), under control=topdown and control=sixdof on the same
# 100 test scenes of both directions (the tables split by direction).
#   python -m mtpi.eval --config-dir sweeps --config-name control_drawer
#   python -m mtpi.analysis.report multirun/control_drawer
defaults:
  - control
  - override /task: drawer
  - _self_

num_episodes: 100
task:
  direction: both  # as generalization.yaml evaluates

hydra:
  sweeper:
    params:
      checkpoint: >-
        'multirun/generalization/data.human_demos=100,experiment=paper,seed=0/train/checkpoints/last.safetensors',
        'multirun/generalization/data.human_demos=0,experiment=paper,seed=0/train/checkpoints/last.safetensors',
        'multirun/generalization/data.human_demos=0,experiment=paper_dp,seed=0/train/checkpoints/last.safetensors',
        'multirun/generalization/data.human_demos=0,experiment=paper_act,seed=0/train/checkpoints/last.safetensors'
