# The paper's human-vs-robot data-scaling heatmap at full size on 2 CPU cores: serve, robot
# {5, 10, 25, 50} x human {0, 25, 50, 100} demos, MT-π (quickstart) in every cell, DP and ACT
# (quickstart_dp, quickstart_act: the same 8000 steps of batch 32) in the human = 0 column,
# training seeds 0, 1, 2, 50 scenes per job on the protocol's own stream (split=final).
# Its pre-registered protocol: docs/results/protocols/heatmap.md (committed before any job ran).
#   python -m mtpi.analysis.campaign sweeps/heatmap_cpu.yaml    # frozen worktree, archive per job
#   python -m mtpi.analysis.report analysis/results/heatmap_cpu
# - 144 jobs, 72 of them skipped at once (DP / ACT at human > 0): 48 MT-π, 12 DP, 12 ACT trainings.
# - A seed draws its own demos: data.robot_demos=N trains on the first N of the seed's permutation
#   of the robot store (the 5 inside the 10 inside the 25 ...), and likewise for the human demos;
#   the store's first data.val_demos episodes are the validation pool of every job.
# - Jobs run row by row (robot demos vary slowest): the robot-5 row of every seed first.
defaults:
  - heatmap
  - _self_

evaluate:
  num_episodes: 50
  split: final
  protocol: heatmap
  seed: 0

hydra:
  sweeper:
    params:
      seed: 0,1,2
      data.robot_demos: 5,10,25,50
      experiment: quickstart,quickstart_dp,quickstart_act
      data.human_demos: 0,25,50,100
