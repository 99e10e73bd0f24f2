# python -m mtpi.collect task=lift embodiment=human num_episodes=20 seed=0 out=data/lift_human
defaults:
  - collect_schema
  - task: lift
  - embodiment: robot
  - _self_

out: ???
num_episodes: 20
seed: 0
workers: 1

hydra:
  run:
    dir: outputs/collect/${task.name}_${embodiment.name}/${now:%Y-%m-%d_%H-%M-%S}
  job:
    chdir: false
