# Exploratory, dev scenes only: why human video lowers MT-π at 50 robot demos in heatmap_cpu
# (97% without it, 88% with 25 human demos, 64 and 82 with 50 on the final scenes; its robot
# validation track error 0.89-0.96 px without, 1.33-1.88 px with). Half of every H+R batch is
# human (data.human_fraction=0.5), so in the preset's 8000 steps H+R trains on half the robot
# samples MT-π (R) does. Twice the steps gives H+R the robot samples of R at 8000: if that
# closes the gap, the budget is the cause; if not, the human data itself costs the robot's
# precision. R at 16000 steps says what more steps alone are worth.
#   python -m mtpi.run --config-dir sweeps --config-name robot_samples_dev hydra/launcher=joblib hydra.launcher.n_jobs=2
#   python -m mtpi.analysis.report multirun/robot_samples_dev
# - 12 trainings (2 step budgets x human {0, 50} x 3 seeds), about 2.5 h of both cores.
defaults:
  - heatmap
  - _self_

evaluate:
  num_episodes: 50
  split: dev  # a question about the record, asked on the dev scenes, never the protocol's

hydra:
  sweeper:
    params:
      data.robot_demos: 50
      experiment: quickstart
      data.human_demos: 0,50
      trainer.steps: 8000,16000
      seed: 0,1,2
