# The drawer's pre-registered run on 2 CPU cores: a motion seen only in human video (robot demos
# push the door right, human demos both ways). Its protocol: docs/results/protocols/drawer.md
# (final; what the dev study, sweeps/drawer_dev.yaml and drawer_share_dev.yaml, decided for it
# is listed there). The matched style is as committed: the robot's execution and the palm anchor.
#   python -m mtpi.analysis.campaign sweeps/drawer_final.yaml    # frozen worktree, archive per job
#   python -m mtpi.analysis.report analysis/results/drawer_final
# - 60 job folders, 25 trainings: MT-π (H+R) per style, MT-π (R), DP and ACT, 5 seeds each; DP and
#   ACT at human 100 and every human-free job at the natural style (the matched one's twin) are
#   recorded skipped at once.
# - Each training seed collects its own demos (generalization.yaml: collect.robot.seed = seed).
# - 100 scenes per job on the protocol's stream, alternating: 50 pushing each way.
defaults:
  - generalization
  - _self_

evaluate:
  num_episodes: 100
  split: final
  protocol: drawer
  seed: 1
  task:
    direction: alternate

hydra:
  sweeper:
    params:
      seed: 0,1,2,3,4
      experiment: quickstart,quickstart_dp,quickstart_act
      style@collect.human.embodiment.style: matched,natural
      data.human_demos: 0,100
