# The whole loop for one configuration: collect (if missing) -> train -> closed-loop eval -> report.
#   python -m mtpi.run experiment=quickstart
# Every train.yaml group and override works here too (encoder=..., loss=kl, data.human_demos=...).
defaults:
  - run_schema
  - task: lift
  - policy: mtpi
  - encoder: resnet18
  - backbone: unet1d
  - loss: diffusion
  - retarget: "on"
  - logger: jsonl
  - embodiment@collect.robot: robot
  - embodiment@collect.human: human
  - control@evaluate.control: topdown  # the tasks here never tilt the gripper; control=sixdof: the paper's 6-DoF
  - _self_
  - experiment: null

out: ${hydra:runtime.output_dir}
seed: 0
data:
  robot_path: data/${task.name}_robot
  human_path: data/${task.name}_human

hydra:
  run:
    dir: outputs/run/${task.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/run/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
