# python -m mtpi.train policy=mtpi task=lift data.robot_path=data/lift_robot data.human_path=data/lift_human
# python -m mtpi.train experiment=smoke            (a tiny model in < 2 minutes on 2 cores)
# python -m mtpi.train ... out=runs/lift resume=true   (continue an interrupted run)
defaults:
  - train_schema
  - task: lift
  - retarget: "on"  # retarget and backbone before policy: a policy can override them (dp, act)
  - backbone: unet1d
  - policy: mtpi
  - encoder: resnet18
  - loss: diffusion
  - logger: jsonl
  - _self_
  - experiment: null

out: ${hydra:runtime.output_dir}
seed: 0

hydra:
  run:
    dir: outputs/train/${task.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/train/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
