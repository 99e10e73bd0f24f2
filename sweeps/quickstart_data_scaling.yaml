# Human-vs-robot data scaling at the quickstart scale: closed-loop success per (robot, human) demos.
#   python -m mtpi.run --config-dir sweeps --config-name quickstart_data_scaling
#   python -m mtpi.analysis.results multirun/quickstart_data_scaling/DATE --rows data.robot_demos --cols data.human_demos
# Episodes are seeded random subsets of data/quickstart (25 robot, 100 human); with
# data.human_demos=0 the retargeter has nothing to learn from and stays the identity.
defaults:
  - run
  - _self_

progress: false
trainer:
  progress: false

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/quickstart_data_scaling/${now:%Y-%m-%d_%H-%M-%S}
  sweeper:
    params:
      experiment: quickstart
      data.robot_demos: 5,10,25
      data.human_demos: 0,25,50,100
