# The control prior, per method: trained checkpoints evaluated under control=topdown (the default
# for every method: yaw-only step rotations, a replan before a gripper change) and control=sixdof
# (the paper's full 6-DoF recovery; for DP and ACT their chunks executed as predicted, which is how
# they ran under topdown before the prior applied to action chunks), on the same 50 test scenes.
# Here: heatmap's checkpoints at 25 robot demos, MT-π with 100 human demos and without, DP, ACT;
# seed 0 (list other checkpoints as in robustness.yaml).
#   python -m mtpi.eval --config-dir sweeps --config-name control
#   python -m mtpi.analysis.report multirun/control
defaults:
  - eval
  - override /task: serve
  - _self_

num_episodes: 50
split: test  # reported: the held-out scenes, never used to choose a setting
workers: 2
resume: true
progress: false

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/${hydra.job.config_name}
    subdir: ${mtpi.job_dir:${hydra.sweeper.params},${hydra.overrides.task}}  # mtpi/resolvers.py
  sweeper:
    params:
      checkpoint: >-
        'multirun/heatmap/data.human_demos=100,data.robot_demos=25,experiment=paper,seed=0/train/checkpoints/last.safetensors',
        'multirun/heatmap/data.human_demos=0,data.robot_demos=25,experiment=paper,seed=0/train/checkpoints/last.safetensors',
        'multirun/heatmap/data.human_demos=0,data.robot_demos=25,experiment=paper_dp,seed=0/train/checkpoints/last.safetensors',
        'multirun/heatmap/data.human_demos=0,data.robot_demos=25,experiment=paper_act,seed=0/train/checkpoints/last.safetensors'
      control: topdown,sixdof
