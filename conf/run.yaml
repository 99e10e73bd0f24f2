# The whole loop for one configuration: collect (if missing) -> train -> closed-loop eval -> report.
#   python -m mtpi.run experiment=quickstart
# Every train.yaml group and override works here too (encoder=..., loss=kl, data.human_demos=...).
defaults:
  - run_schema
  - task: lift
  - retarget: "on"  # retarget and backbone before policy: a policy can override them (dp, act)
  - backbone: unet1d
  - policy: mtpi
  - encoder: resnet18
  - loss: diffusion
  - logger: jsonl
  - embodiment@collect.robot.embodiment: robot
  - embodiment@collect.human.embodiment: human
  - control@evaluate.control: topdown  # the tasks here never tilt the gripper; control=sixdof: the paper's 6-DoF
  - perturb@evaluate.perturb: none  # perturb=cameras|lighting|appearance (conf/eval.yaml)
  - _self_
  - experiment: null

out: ${hydra:runtime.output_dir}
seed: 0
data:  # one store per task + options, embodiment, recording, seed and count (mtpi/data/store_key.py)
  robot_path: ${mtpi.store:collect.robot}
  human_path: ${mtpi.store:collect.human}

# collect.robot / collect.human / evaluate are whole collect / eval configs (conf/collect.yaml,
# conf/eval.yaml): the run points them at its task and stores; any of their fields can be set,
# e.g. collect.human.task.direction=both (human demos of both ways, robot demos of task.direction)
collect:
  robot:
    task: {name: "${task.name}", direction: "${task.direction}", max_steps: "${task.max_steps}"}
    out: ${data.robot_path}
    num_episodes: 25
    workers: 2
    progress: ${progress}
  human:
    task: {name: "${task.name}", direction: "${task.direction}", max_steps: "${task.max_steps}"}
    out: ${data.human_path}
    num_episodes: 100
    record:  # what the policy sees must be the same in both embodiments' data
      frame_skip: ${collect.robot.record.frame_skip}
      camera: {width: "${collect.robot.record.camera.width}", height: "${collect.robot.record.camera.height}", shadows: "${collect.robot.record.camera.shadows}"}
    seed: ${collect.robot.seed}
    workers: ${collect.robot.workers}
    max_retries: ${collect.robot.max_retries}
    progress: ${progress}
evaluate:
  task: {name: "${task.name}", direction: "${task.direction}", max_steps: "${task.max_steps}"}
  camera: {width: "${collect.robot.record.camera.width}", height: "${collect.robot.record.camera.height}", shadows: "${collect.robot.record.camera.shadows}"}  # as in training
  num_episodes: 20
  workers: 2
  progress: ${progress}

hydra:
  run:
    dir: outputs/run/${task.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/run/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra.job.num}
  job:
    chdir: false
