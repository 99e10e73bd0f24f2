# The drawer's second pre-registered run: the human-only push on training runs no record has
# made. drawer_final's MT-π (H+R, matched) models are the dev study's own (training seeds 0-4,
# the same demos and code path: python -m mtpi.studies.shared_trainings, its table in
# analysis/results/drawer_final_shared), so its fresh scenes re-measured models the preset was
# chosen with. Its protocol: docs/results/protocols/drawer_fresh.md.
#   python -m mtpi.analysis.campaign sweeps/drawer_fresh.yaml    # frozen worktree, archive per job
#   python -m mtpi.analysis.report analysis/results/drawer_fresh
# - 10 trainings: MT-π (H+R, matched) and MT-π (R), training seeds 5-9, each its own demos.
# - 100 scenes per job on a stream of its own (final split, scene seed 2), 50 pushing each way.
defaults:
  - drawer_final
  - _self_

evaluate:
  protocol: drawer_fresh
  seed: 2

hydra:
  sweeper:
    params:
      seed: 5,6,7,8,9
      experiment: quickstart
      style@collect.human.embodiment.style: matched
      data.human_demos: 0,100
