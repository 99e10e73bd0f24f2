# control on 2 CPU cores: heatmap_mini's checkpoints at 10 robot demos (MT-π with 50 human demos
# and without, DP, ACT) under control=topdown and control=sixdof, 50 test scenes per job.
#   python -m mtpi.run --config-dir sweeps --config-name heatmap_mini      (first: the checkpoints)
#   python -m mtpi.eval --config-dir sweeps --config-name control_mini
#   python -m mtpi.analysis.report multirun/control_mini
defaults:
  - control
  - _self_

hydra:
  sweeper:
    params:
      checkpoint: >-
        'multirun/heatmap_mini/data.human_demos=50,data.robot_demos=10,experiment=quickstart,seed=0/train/checkpoints/last.safetensors',
        'multirun/heatmap_mini/data.human_demos=0,data.robot_demos=10,experiment=quickstart,seed=0/train/checkpoints/last.safetensors',
        'multirun/heatmap_mini/data.human_demos=0,data.robot_demos=10,experiment=quickstart_dp,seed=0/train/checkpoints/last.safetensors',
        'multirun/heatmap_mini/data.human_demos=0,data.robot_demos=10,experiment=quickstart_act,seed=0/train/checkpoints/last.safetensors'
