# control_drawer on 2 CPU cores: generalization_mini's checkpoints (MT-π with 100 human demos and
# without, DP, ACT; seed 0) under control=topdown and control=sixdof, 100 test scenes per job;
# the baselines first (the prior changed what they run; MT-π's serve twin is control_mini).
#   python -m mtpi.run --config-dir sweeps --config-name generalization_mini  (first: the checkpoints)
#   python -m mtpi.eval --config-dir sweeps --config-name control_drawer_mini
#   python -m mtpi.analysis.report multirun/control_drawer_mini
defaults:
  - control_drawer
  - _self_

hydra:
  sweeper:
    params:
      checkpoint: >-
        'multirun/generalization_mini/data.human_demos=0,experiment=quickstart_dp,seed=0/train/checkpoints/last.safetensors',
        'multirun/generalization_mini/data.human_demos=0,experiment=quickstart_act,seed=0/train/checkpoints/last.safetensors',
        'multirun/generalization_mini/data.human_demos=100,experiment=quickstart,seed=0/train/checkpoints/last.safetensors',
        'multirun/generalization_mini/data.human_demos=0,experiment=quickstart,seed=0/train/checkpoints/last.safetensors'
