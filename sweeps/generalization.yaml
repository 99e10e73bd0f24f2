# The paper's drawer table: generalization to a motion seen only in human video. Robot demos push
# the drawer's door one way (right), human demos push both ways; every job is evaluated on 100
# test scenes of both directions (each scene's direction is recorded: the tables split by it, ~50
# each). MT-π with human demos (H+R) and without (R: human_demos=0), DP and ACT; 3 training seeds.
# Paper: pushing left (human-only) 18/20 with human data vs 0/10 for the others. Paper-sized
# models (GPU jobs); generalization_mini is the 2-core twin.
#   python -m mtpi.run --config-dir sweeps --config-name generalization
#   python -m mtpi.analysis.report multirun/generalization
# Resumes in place, caches its stores and skips DP / ACT at human > 0 as heatmap.yaml says.
defaults:
  - run
  - override /task: drawer
  - _self_

resume: true
progress: false
trainer:
  progress: false
logger:  # with logger=wandb: a group per sweep, a job's overrides as its name and tags
  group: ${hydra:job.config_name}
  run_name: ${hydra:job.override_dirname}
  tags: ${hydra:overrides.task}
task:
  direction: right  # the robot demos
data:
  robot_path: ${mtpi.store:collect.robot}
  human_path: ${mtpi.store:collect.human}
collect:
  robot:
    num_episodes: ${mtpi.with_val:25}  # 25 counted + the data.val_demos validation pool
    # each training seed its own demonstrations (the human store's seed follows), so an
    # interval over seeds covers the data too (every demo of a store is trained on: no subsets)
    seed: ${seed}
  human:
    num_episodes: ${mtpi.with_val:100}
    task:
      direction: both
evaluate:
  num_episodes: 100
  split: test  # reported: the held-out scenes, never used to choose a setting
  task:
    direction: both

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/${hydra.job.config_name}
    subdir: ${mtpi.job_dir:${hydra.sweeper.params},${hydra.overrides.task}}  # mtpi/resolvers.py
  sweeper:
    params:
      experiment: paper,paper_dp,paper_act
      data.human_demos: 0,100
      seed: 0,1,2
