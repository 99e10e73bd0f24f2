# ACT's learning rate at the CPU budget, chosen on the dev scenes: heatmap_mini's ACT cell (serve,
# 10 robot demos, 8000 steps of batch 32) at the rate every CPU preset uses (1e-3) and at 1e-4,
# 50 dev scenes per job. ACT's authors train at 1e-5 with batch 8 and a pretrained ResNet-18 for
# far longer; scaled linearly to batch 32 that is 4e-5, below both rates tried here.
#   python -m mtpi.run --config-dir sweeps --config-name act_lr_mini [hydra/launcher=joblib hydra.launcher.n_jobs=2]
#   python -m mtpi.analysis.report multirun/act_lr_mini
defaults:
  - heatmap_mini
  - _self_

evaluate:
  split: dev  # a choice: made on the dev scenes, never on the reported ones

hydra:
  sweeper:
    params:
      data.robot_demos: 10
      experiment: quickstart_act
      data.human_demos: 0
      trainer.lr: 1e-3,1e-4
      seed: 0
