# robustness on 2 CPU cores: heatmap_mini's checkpoints at 10 robot demos, MT-π with 50 human
# demos and DP, each under no change, moved cameras, lighting and appearance (50 scenes per job).
#   python -m mtpi.run --config-dir sweeps --config-name heatmap_mini      (first: the checkpoints)
#   python -m mtpi.eval --config-dir sweeps --config-name robustness_mini
#   python -m mtpi.analysis.report multirun/robustness_mini
defaults:
  - robustness
  - _self_

hydra:
  sweeper:
    params:
      checkpoint: >-
        'multirun/heatmap_mini/data.human_demos=50,data.robot_demos=10,experiment=quickstart,seed=0/train/checkpoints/last.safetensors',
        'multirun/heatmap_mini/data.human_demos=0,data.robot_demos=10,experiment=quickstart_dp,seed=0/train/checkpoints/last.safetensors'
