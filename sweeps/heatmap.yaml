# The paper's human-vs-robot data-scaling heatmap on serve: closed-loop success of MT-π in every
# (robot demos, human demos) cell, of DP and ACT in the human = 0 column, 3 training seeds per
# cell, 50 test scenes per job. Paper-sized models: one GPU per job (docs/sweeps.md "Sweeps on a Slurm
# cluster"); heatmap_cpu is its 2-core twin (the full grid), heatmap_mini its 2x2 corner.
#   python -m mtpi.run --config-dir sweeps --config-name heatmap [hydra/launcher=slurm hydra.launcher.partition=gpu]
#   python -m mtpi.analysis.report multirun/heatmap
# - DP and ACT learn from robot demos only: their jobs in a human > 0 column end at once with
#   status "skipped" (their human = 0 job is the cell).
# - The same command again finishes what is missing: finished jobs are kept (resume=true), an
#   interrupted one continues from its last checkpoint. Job folders are named by their overrides.
# - One robot store (50 counted + data.val_demos) and one human store (100 + data.val_demos) serve every
#   job (data/cache, under a file lock); the demo subsets are nested (the 5 inside the 10).
#   Every job is evaluated on the same 50 scenes of the test split (evaluate.split, evaluate.seed).
defaults:
  - run
  - override /task: serve
  - _self_

resume: true
progress: false
trainer:
  progress: false
logger:  # with logger=wandb: a group per sweep, a job's overrides as its name and tags
  group: ${hydra:job.config_name}
  run_name: ${hydra:job.override_dirname}
  tags: ${hydra:overrides.task}
data:  # the cached stores, also under presets that name their own (cpu_budget)
  robot_path: ${mtpi.store:collect.robot}
  human_path: ${mtpi.store:collect.human}
collect:
  robot:
    num_episodes: ${mtpi.with_val:50}
  human:
    num_episodes: ${mtpi.with_val:100}
evaluate:
  num_episodes: 50
  split: test  # reported: the held-out scenes, never used to choose a setting

hydra:
  mode: MULTIRUN
  sweep:
    dir: multirun/${hydra.job.config_name}
    subdir: ${mtpi.job_dir:${hydra.sweeper.params},${hydra.overrides.task}}  # mtpi/resolvers.py
  sweeper:
    params:  # jobs run row by row: every method at 5 robot demos first
      data.robot_demos: 5,10,25,50
      experiment: paper,paper_dp,paper_act
      data.human_demos: 0,25,50,100
      seed: 0,1,2
