# python -m mtpi.eval policy=oracle task=lift num_episodes=20
# python -m mtpi.eval checkpoint=PATH task=lift num_episodes=50 video=true
# python -m mtpi.eval checkpoint=PATH task=lift split=test   (held-out scenes; default: dev, the
#   scenes settings are chosen on)
defaults:
  - eval_schema
  - task: lift
  - optional policy: null
  - control: topdown  # the tasks here never tilt the gripper; control=sixdof: the paper's 6-DoF
  - perturb: none  # perturb=cameras|lighting|appearance: seeded test-time changes (robustness)
  - _self_

num_episodes: 50
seed: 0
workers: 1
video: false

hydra:
  run:
    dir: outputs/eval/${task.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/eval/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
