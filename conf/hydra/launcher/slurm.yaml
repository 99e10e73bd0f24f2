# Sweeps on a Slurm cluster, a GPU per job:   hydra/launcher=slurm hydra.launcher.partition=gpu
# (submitit; every field of hydra-submitit-launcher's submitit_slurm can be set the same way).
# Sized for one paper-sized MT-π / DP / ACT job: training + a 50-scene closed-loop evaluation.
defaults:
  - submitit_slurm

partition: null  # your cluster's GPU partition
timeout_min: 360
gpus_per_node: 1
tasks_per_node: 1
cpus_per_task: 8  # the evaluation's render workers (evaluate.workers) and data loading
mem_gb: 48
array_parallelism: 48  # jobs of the sweep running at once
setup:  # run before each job, e.g. headless rendering on the GPU node
  - export MUJOCO_GL=egl
